# The Timed Get Up & Go test (Podsiadlo & Richardson, 1991): the patient
# stands up from a chair, walks 3 metres, turns, walks back and sits down.
# The total is the time in seconds, from "go" until the patient sits again.
protocol: get_up_and_go
name:
  en: Timed Get Up and Go test
  es: prueba cronometrada de levantarse y andar
  fr: test chronométré du lever et de la marche
kind: timed
languages: [en, es, fr]
reference: "Podsiadlo D, Richardson S. The timed 'Up & Go'. J Am Geriatr Soc. 1991;39:142-148."

phrases:
  greeting:
    en: "Hello {patient}, I am the assistant robot. Nice to meet you."
    es: "Hola, {patient}. Soy el robot asistente. Encantado de conocerle."
    fr: "Bonjour {patient}, je suis le robot assistant. Enchanté de vous rencontrer."
  intro:
    en: "Now we are going to do a short walking test. I will time how long it takes."
    es: "Ahora vamos a hacer una pequeña prueba de marcha. Voy a medir cuánto tiempo tarda."
    fr: "Maintenant, nous allons faire un petit test de marche. Je vais mesurer le temps que cela prend."
  instructions:
    en: "Please sit on the chair, with your back against it and your arms resting. When I say go, stand up, walk to the line on the floor, three metres away, turn around, walk back to the chair and sit down again. Walk at your usual pace, safely. If you normally use a walking stick, you can use it."
    es: "Por favor, siéntese en la silla, con la espalda apoyada y los brazos descansando. Cuando le diga ya, levántese, camine hasta la línea del suelo, a tres metros, dé la vuelta, vuelva a la silla y siéntese otra vez. Camine a su paso de siempre, con seguridad. Si suele usar bastón, puede usarlo."
    fr: "Asseyez-vous sur la chaise, le dos contre le dossier et les bras posés. Quand je dirai partez, levez-vous, marchez jusqu'à la ligne au sol, à trois mètres, faites demi-tour, revenez à la chaise et asseyez-vous de nouveau. Marchez à votre rythme habituel, en sécurité. Si vous utilisez une canne d'habitude, vous pouvez la prendre."
  start:
    en: "Ready? Go!"
    es: "¿Preparado? ¡Ya!"
    fr: "Prêt ? Partez !"
  call_back:
    en: "{patient}, please come back in front of me."
    es: "{patient}, por favor, vuelva delante de mí."
    fr: "{patient}, revenez devant moi, s'il vous plaît."
  goodbye:
    en: "Thank you, {patient}. We have finished. Goodbye!"
    es: "Gracias, {patient}. Hemos terminado. ¡Adiós!"
    fr: "Merci, {patient}. Nous avons terminé. Au revoir !"
  notify:
    en: "{patient} has done the {protocol} in {total} seconds."
    es: "{patient} ha hecho la {protocol} en {total} segundos."
    fr: "{patient} a fait le {protocol} en {total} secondes."

# What the body tracker follows, in order.
phases: [sitting, standing_up, walking_out, turning, walking_back, sitting_down]

# In seconds; a band holds min <= t < max, the last one is open-ended.
bands:
  - {min: 0, max: 10, label: {en: normal mobility, es: movilidad normal, fr: mobilité normale}}
  - {min: 10, max: 20, label: {en: "good mobility, independent", es: "buena movilidad, independiente", fr: "bonne mobilité, autonome"}}
  - {min: 20, max: 30, label: {en: mobility problems, es: problemas de movilidad, fr: problèmes de mobilité}}
  - {min: 30, label: {en: "impaired mobility, risk of falls", es: "movilidad alterada, riesgo de caídas", fr: "mobilité altérée, risque de chute"}}
