# The Timed Get Up & Go test (Podsiadlo & Richardson, 1991): the patient
# stands up from a chair, walks 3 metres, turns, walks back and sits down.
# The total is the time in seconds, from "go" until the patient sits again.
# Before the walk the robot asks whether the patient uses a walking aid (the
# answer is recorded with the time: it does not score). While the patient
# walks, the body tracker's joints give the observational grade of the
# original "Get-up and Go" (Mathias, Nayak & Isaacs 1986: 1 normal to 5
# severely abnormal), estimated by CLARC from the walk's speed, stops, sway
# and turn (clarc.agents.motion says how), for the clinician to confirm or
# change in review (`clarc sessions review ID grade N`).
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
  options:
    en: "The answers are: {options}."
    es: "Las respuestas son: {options}."
    fr: "Les réponses sont : {options}."
  describe:
    en: "Let me explain. {question} A walking aid is a stick, a crutch or a frame you lean on to walk. The answers are: {options}. Say the number, or touch the answer on the screen."
    es: "Se lo explico. {question} Una ayuda para caminar es un bastón, una muleta o un andador en el que se apoya para andar. Las respuestas son: {options}. Diga el número, o toque la respuesta en la pantalla."
    fr: "Je vous explique. {question} Une aide à la marche est une canne, une béquille ou un déambulateur sur lequel vous vous appuyez pour marcher. Les réponses sont : {options}. Dites le numéro, ou touchez la réponse sur l'écran."
  notify:
    en: "{patient} has done the {protocol} in {total} seconds."
    es: "{patient} ha hecho la {protocol} en {total} segundos."
    fr: "{patient} a fait le {protocol} en {total} secondes."

numbers:
  en: [one, two, three]
  es: [uno, dos, tres]
  fr: [un, deux, trois]

# Asked before the instructions; recorded beside the time (the score is the
# aid's kind, 0 none, 1 a stick or crutch, 2 a frame: it is not added to the time).
items:
  - id: walking_aid
    text:
      en: "Before we start: do you normally use a walking aid?"
      es: "Antes de empezar: ¿suele usar alguna ayuda para caminar?"
      fr: "Avant de commencer : utilisez-vous d'habitude une aide à la marche ?"
    options:
      - {score: 0, text: {en: "No, I walk without one", es: "No, camino sin ayuda", fr: "Non, je marche sans aide"}}
      - {score: 1, text: {en: "A walking stick or a crutch", es: "Un bastón o una muleta", fr: "Une canne ou une béquille"}}
      - {score: 2, text: {en: "A walking frame", es: "Un andador", fr: "Un déambulateur"}}

# The observational grade, 1 to 5 (Mathias 1986's scale; the estimate from
# the tracker is CLARC's, the grade is the clinician's once reviewed).
grades:
  source: "Mathias S, Nayak USL, Isaacs B. Balance in elderly patients: the 'get-up and go' test. Arch Phys Med Rehabil. 1986;67:387-389."
  labels:
    - {en: normal, es: normal, fr: normal}
    - {en: very slightly abnormal, es: muy levemente anormal, fr: très légèrement anormal}
    - {en: mildly abnormal, es: levemente anormal, fr: légèrement anormal}
    - {en: moderately abnormal, es: moderadamente anormal, fr: modérément anormal}
    - {en: "severely abnormal (at risk of falling during the test)", es: "gravemente anormal (riesgo de caída durante la prueba)", fr: "sévèrement anormal (risque de chute pendant le test)"}

# What the body tracker follows, in order.
phases: [sitting, standing_up, walking_out, turning, walking_back, sitting_down]

# In seconds; a band holds min <= t < max, the last one is open-ended.
# The cut-offs are the published ones, each band citing its source:
# - under 10 s: normal limits for healthy older adults, and 20 s or more:
#   dependent in mobility, 30 s or more: dependent in most activities
#   (Podsiadlo & Richardson 1991);
# - 13.5 s or more: at risk of falls; in community-dwelling older adults the
#   test identified fallers with 87 % sensitivity and specificity at this
#   cut-off (Shumway-Cook, Brauer & Woollacott 2000). The CDC's STEADI
#   toolkit uses 12 s or more as "at risk of falling": a stricter screen,
#   not used for the bands here.
bands:
  - {min: 0, max: 10, label: {en: normal mobility, es: movilidad normal, fr: mobilité normale},
     source: "Podsiadlo D, Richardson S. J Am Geriatr Soc. 1991;39:142-148 (under 10 s: normal limits)."}
  - {min: 10, max: 13.5, label: {en: "independent, slower than normal", es: "independiente, más lento de lo normal", fr: "autonome, plus lent que la normale"},
     source: "Podsiadlo D, Richardson S. J Am Geriatr Soc. 1991;39:142-148 (under 20 s: independent in transfers); Shumway-Cook A, Brauer S, Woollacott M. Phys Ther. 2000;80:896-903 (falls from 13.5 s)."}
  - {min: 13.5, max: 20, label: {en: "risk of falls", es: "riesgo de caídas", fr: "risque de chute"},
     source: "Shumway-Cook A, Brauer S, Woollacott M. Predicting the probability for falls in community-dwelling older adults using the Timed Up & Go Test. Phys Ther. 2000;80:896-903 (13.5 s or more)."}
  - {min: 20, max: 30, label: {en: "mobility problems, risk of falls", es: "problemas de movilidad, riesgo de caídas", fr: "problèmes de mobilité, risque de chute"},
     source: "Podsiadlo D, Richardson S. J Am Geriatr Soc. 1991;39:142-148 (20 s or more: dependent in mobility); Shumway-Cook A et al. Phys Ther. 2000;80:896-903."}
  - {min: 30, label: {en: "impaired mobility, risk of falls", es: "movilidad alterada, riesgo de caídas", fr: "mobilité altérée, risque de chute"},
     source: "Podsiadlo D, Richardson S. J Am Geriatr Soc. 1991;39:142-148 (30 s or more: dependent); Shumway-Cook A et al. Phys Ther. 2000;80:896-903."}
