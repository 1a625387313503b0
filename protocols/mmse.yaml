# A cognitive screening with the structure and scoring of the Mini-Mental
# State Examination (Folstein MF, Folstein SE, McHugh PR. "Mini-mental state":
# a practical method for grading the cognitive state of patients for the
# clinician. J Psychiatr Res. 1975;12(3):189-198): 30 points, orientation to
# time (5) and place (5), registration (3), attention (5: serial sevens),
# recall (3), naming (2), repetition (1), a three-stage command (3), reading
# and obeying (1), writing a sentence (1) and copying a drawing (1).
# The wording is CLARC's own in every language (the MMSE's text is
# copyrighted: PAR Inc.); so are the words to remember, the objects and the
# sentence. It is a screening aid for the clinician, not a diagnosis.
#
# Items with `open:` are asked without cues: the question alone, no options
# read out or shown; the patient says the answer and the words recognised are
# scored (clarc.session.protocol.open says how; "I don't know" and a wrong
# answer score 0; after a silence the question is asked once more, alone).
# Items with `observe:` are done, not said, and the robot watches (Folstein's
# scoring): `eyes` (the panel shows its `shows:` text; the camera sees the eyes
# closed within 10 s: 1 point), `command` (the body tracker follows the hands:
# 1 point a stage, the paper taken in the right hand, folded, put on the floor),
# `copying` (the panel shows the figure, the patient copies it on the tablet;
# 1 point when both figures have five sides and intersect in a four-sided one,
# judged from the strokes: clarc.pelea.figures) and `writing` (the sentence
# written on the tablet is kept as an image for the clinician, who scores it
# with `clarc sessions review`; the total is not interpreted until then).
# `pictures:` names what the panel shows (drawn by hal.pictures).
protocol: mmse
name:
  en: cognitive screening
  es: cribado cognitivo
  fr: dépistage cognitif
kind: questionnaire
languages: [en, es, fr]
reference: "Structure and scoring of Folstein MF, Folstein SE, McHugh PR. Mini-Mental State. J Psychiatr Res. 1975;12:189-198 (own wording). Cut-offs: Tombaugh TN, McIntyre NJ. The Mini-Mental State Examination: a comprehensive review. J Am Geriatr Soc. 1992;40:922-935."
# The CLARC paper's screening threshold: the report says whether the total is above it.
threshold: {above: 20, source: "the CLARC paper's criterion, MMSE > 20"}

phrases:
  greeting:
    en: "Hello {patient}, I am the assistant robot. Nice to meet you."
    es: "Hola, {patient}. Soy el robot asistente. Encantado de conocerle."
    fr: "Bonjour {patient}, je suis le robot assistant. Enchanté de vous rencontrer."
  intro:
    en: "Now I am going to ask you some questions to exercise your memory and attention. Some are easy and some are harder: just do your best, and answer in your own words."
    es: "Ahora le voy a hacer unas preguntas para ejercitar la memoria y la atención. Algunas son fáciles y otras más difíciles: hágalo lo mejor que pueda, y conteste con sus palabras."
    fr: "Maintenant, je vais vous poser quelques questions pour exercer votre mémoire et votre attention. Certaines sont faciles, d'autres plus difficiles : faites de votre mieux, et répondez avec vos mots."
  options:
    en: "The answers are: {options}."
    es: "Las respuestas son: {options}."
    fr: "Les réponses sont : {options}."
  describe:
    en: "Let me explain. {question} Take your time, there is no hurry. The answers are: {options}. Say the number, or touch the answer on the screen."
    es: "Se lo explico. {question} Tómese su tiempo, no hay prisa. Las respuestas son: {options}. Diga el número, o toque la respuesta en la pantalla."
    fr: "Je vous explique. {question} Prenez votre temps, rien ne presse. Les réponses sont : {options}. Dites le numéro, ou touchez la réponse sur l'écran."
  again:
    en: "Take your time, there is no hurry. {question}"
    es: "Tómese su tiempo, no hay prisa. {question}"
    fr: "Prenez votre temps, rien ne presse. {question}"
  call_back:
    en: "{patient}, please come back in front of me."
    es: "{patient}, por favor, vuelva delante de mí."
    fr: "{patient}, revenez devant moi, s'il vous plaît."
  goodbye:
    en: "Thank you, {patient}. You did very well. We have finished. Goodbye!"
    es: "Gracias, {patient}. Lo ha hecho muy bien. Hemos terminado. ¡Adiós!"
    fr: "Merci, {patient}. Vous avez très bien fait. Nous avons terminé. Au revoir !"
  notify:
    en: "{patient} has finished the {protocol}: {total} of {max_total} points."
    es: "{patient} ha terminado el {protocol}: {total} de {max_total} puntos."
    fr: "{patient} a terminé le {protocol} : {total} sur {max_total} points."
  notify_incomplete:
    en: "{patient} has finished the {protocol}, incomplete: {answered} of {items} items scored; {total} points from those; not interpreted."
    es: "{patient} ha terminado el {protocol}, incompleto: {answered} de {items} ítems puntuados; {total} puntos en ellos; sin interpretar."
    fr: "{patient} a terminé le {protocol}, incomplet : {answered} sur {items} items notés ; {total} points sur ceux-ci ; non interprété."
  notify_review:
    en: "{patient} has finished the {protocol}: {total} points from the items the robot scored; {review} item(s) wait for your review before the total is interpreted."
    es: "{patient} ha terminado el {protocol}: {total} puntos en los ítems que puntuó el robot; {review} ítem(s) esperan su revisión antes de interpretar el total."
    fr: "{patient} a terminé le {protocol} : {total} points sur les items notés par le robot ; {review} item(s) attendent votre relecture avant que le total soit interprété."

# Up to twelve: the month item reads twelve options.
numbers:
  en: [one, two, three, four, five, six, seven, eight, nine, ten, eleven, twelve]
  es: [uno, dos, tres, cuatro, cinco, seis, siete, ocho, nueve, diez, once, doce]
  fr: [un, deux, trois, quatre, cinq, six, sept, huit, neuf, dix, onze, douze]

# What the open questions hear besides the right answer (the session's date,
# and its site: clarc.session.protocol.open.SITES), in each language.
answers:
  weekday:
    en: [Monday, Tuesday, Wednesday, Thursday, Friday, Saturday, Sunday]
    es: [lunes, martes, miércoles, jueves, viernes, sábado, domingo]
    fr: [lundi, mardi, mercredi, jeudi, vendredi, samedi, dimanche]
  month:
    en: [January, February, March, April, May, June, July, August, September, October, November, December]
    es: [enero, febrero, marzo, abril, mayo, junio, julio, agosto, septiembre, octubre, noviembre, diciembre]
    fr: [janvier, février, mars, avril, mai, juin, juillet, août, septembre, octobre, novembre, décembre]
  season:
    en: [spring, summer, autumn, winter]
    es: [primavera, verano, otoño, invierno]
    fr: [printemps, été, automne, hiver]
  country:
    en: [Spain, France, Portugal, Italy, England, Germany]
    es: [España, Francia, Portugal, Italia, Inglaterra, Alemania]
    fr: [Espagne, France, Portugal, Italie, Angleterre, Allemagne]
  region:
    en: [Madrid, Catalonia, Andalusia, Valencia, Galicia, Castile]
    es: [Madrid, Cataluña, Andalucía, Valencia, Galicia, Castilla]
    fr: [Madrid, Catalogne, Andalousie, Valence, Galice, Castille]
  city:
    en: [Madrid, Barcelona, Seville, Valencia, Paris]
    es: [Madrid, Barcelona, Sevilla, Valencia, París]
    fr: [Madrid, Barcelone, Séville, Valence, Paris]
  building:
    en: [hospital, home, house, clinic, school, hotel, church, shop]
    es: [hospital, casa, clínica, colegio, hotel, iglesia, tienda, residencia]
    fr: [hôpital, maison, clinique, école, hôtel, église, magasin]
  floor:
    en: [ground floor, first floor, second floor, third floor, basement]
    es: [planta baja, primera planta, segunda planta, tercera planta, sótano]
    fr: [rez-de-chaussée, premier étage, deuxième étage, troisième étage, sous-sol]

items:
  # -- orientation to time (5 points, 1 each)
  - id: year
    text: {en: "What year is it?", es: "¿En qué año estamos?", fr: "En quelle année sommes-nous ?"}
    open: year
  - id: season
    text: {en: "What season of the year is it?", es: "¿En qué estación del año estamos?", fr: "En quelle saison sommes-nous ?"}
    open: season
  - id: date
    text: {en: "What day of the month is it today?", es: "¿A qué día del mes estamos?", fr: "Quel jour du mois sommes-nous ?"}
    open: date
  - id: weekday
    text: {en: "What day of the week is it today?", es: "¿Qué día de la semana es hoy?", fr: "Quel jour de la semaine sommes-nous ?"}
    open: weekday
  - id: month
    text: {en: "What month are we in?", es: "¿En qué mes estamos?", fr: "En quel mois sommes-nous ?"}
    open: month
  # -- orientation to place (5 points, 1 each)
  - id: country
    text: {en: "What country are we in?", es: "¿En qué país estamos?", fr: "Dans quel pays sommes-nous ?"}
    open: country
  - id: region
    text: {en: "What region of the country are we in?", es: "¿En qué comunidad o región estamos?", fr: "Dans quelle région sommes-nous ?"}
    open: region
  - id: city
    text: {en: "What city are we in?", es: "¿En qué ciudad estamos?", fr: "Dans quelle ville sommes-nous ?"}
    open: city
  - id: building
    text: {en: "What kind of building are we in now?", es: "¿En qué tipo de edificio estamos ahora?", fr: "Dans quel genre de bâtiment sommes-nous maintenant ?"}
    open: building
  - id: floor
    text: {en: "What floor of the building are we on?", es: "¿En qué planta del edificio estamos?", fr: "À quel étage du bâtiment sommes-nous ?"}
    open: floor

  # -- registration (3 points: one per word said back)
  - id: registration
    text:
      en: "Listen carefully: key, bread, river. Please say these three words back to me, and try to remember them."
      es: "Escuche con atención: llave, pan, río. Repita estas tres palabras, e intente recordarlas."
      fr: "Écoutez bien : clé, pain, rivière. Répétez ces trois mots, et essayez de vous en souvenir."
    open: {words: {en: [key, bread, river], es: [llave, pan, río], fr: [clé, pain, rivière]}}

  # -- attention and calculation (5 points: serial sevens)
  - id: attention
    text:
      en: "Please count backwards from one hundred, taking away seven each time, five times. Tell me each number."
      es: "Cuente hacia atrás desde cien, restando siete cada vez, cinco veces. Dígame cada número."
      fr: "Comptez à rebours à partir de cent, en retirant sept à chaque fois, cinq fois. Dites-moi chaque nombre."
    open: {sevens: 100}

  # -- recall (3 points)
  - id: recall
    text:
      en: "Do you remember the three words I said before? Please tell me them."
      es: "¿Recuerda las tres palabras que le dije antes? Dígamelas, por favor."
      fr: "Vous souvenez-vous des trois mots que je vous ai dits tout à l'heure ? Dites-les-moi, s'il vous plaît."
    open: {words: {en: [key, bread, river], es: [llave, pan, río], fr: [clé, pain, rivière]}}

  # -- language
  - id: naming
    text:
      en: "Please look at the two pictures on my screen, and tell me what each object is called."
      es: "Mire los dos dibujos de mi pantalla, y dígame cómo se llama cada objeto."
      fr: "Regardez les deux dessins sur mon écran, et dites-moi comment s'appelle chaque objet."
    pictures: [pencil, watch]
    open: {words: {en: [pencil, watch], es: [lápiz, reloj], fr: [crayon, montre]}}
  - id: repetition
    text:
      en: "Please repeat after me: the sun shines on the quiet village."
      es: "Repita después de mí: el sol brilla sobre el pueblo tranquilo."
      fr: "Répétez après moi : le soleil brille sur le village tranquille."
    open: {sentence: {en: "the sun shines on the quiet village", es: "el sol brilla sobre el pueblo tranquilo", fr: "le soleil brille sur le village tranquille"}}
  - id: command
    text:
      en: "Here is a sheet of paper. Take it in your right hand, fold it in half, and put it on the floor."
      es: "Aquí tiene una hoja de papel. Cójala con la mano derecha, dóblela por la mitad y déjela en el suelo."
      fr: "Voici une feuille de papier. Prenez-la dans la main droite, pliez-la en deux et posez-la par terre."
    observe: command
  - id: reading
    text:
      en: "Please read what is written on my screen, and do what it says."
      es: "Lea lo que pone en mi pantalla, y haga lo que dice."
      fr: "Lisez ce qui est écrit sur mon écran, et faites ce qu'il dit."
    observe: eyes
    shows: {en: "CLOSE YOUR EYES", es: "CIERRE LOS OJOS", fr: "FERMEZ LES YEUX"}
  - id: writing
    text:
      en: "Please write a sentence of your own on the tablet, with your finger, and touch Done when you have finished."
      es: "Escriba una frase suya en la tableta, con el dedo, y toque Hecho cuando termine."
      fr: "Écrivez une phrase de votre choix sur la tablette, avec le doigt, et touchez Terminé quand vous avez fini."
    observe: writing
  - id: copying
    text:
      en: "Please copy the drawing on my screen onto the tablet, with your finger, and touch Done when you have finished."
      es: "Copie en la tableta el dibujo de mi pantalla, con el dedo, y toque Hecho cuando termine."
      fr: "Copiez sur la tablette le dessin de mon écran, avec le doigt, et touchez Terminé quand vous avez fini."
    observe: copying
    pictures: [pentagons]

# min and max are inclusive; the bands cover 0-30. Tombaugh & McIntyre 1992's
# grading: 24-30 no cognitive impairment, 18-23 mild, 0-17 severe. The CLARC
# paper screens with MMSE > 20 (the report shows where the total stands).
bands:
  - {min: 0, max: 17, label: {en: possible severe cognitive impairment, es: posible deterioro cognitivo grave, fr: possible trouble cognitif sévère}, source: "Tombaugh TN, McIntyre NJ. J Am Geriatr Soc. 1992;40:922-935 (0-17 severe)"}
  - {min: 18, max: 23, label: {en: possible mild cognitive impairment, es: posible deterioro cognitivo leve, fr: possible trouble cognitif léger}, source: "Tombaugh TN, McIntyre NJ. J Am Geriatr Soc. 1992;40:922-935 (18-23 mild)"}
  - {min: 24, max: 30, label: {en: no cognitive impairment detected, es: sin deterioro cognitivo detectado, fr: pas de trouble cognitif détecté}, source: "Tombaugh TN, McIntyre NJ. J Am Geriatr Soc. 1992;40:922-935 (24-30 normal)"}
