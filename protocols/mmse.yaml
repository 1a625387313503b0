# A short cognitive screening in the style of the Mini-Mental State
# Examination: orientation, registration, attention, recall and language.
# The wording is CLARC's own (it is not the MMSE's text), and so are the 0-20
# scale and its bands: a screening aid for the clinician, not a diagnosis.
#
# Items with `check:` are open questions: their options are built for each
# session from its date and place (the right answer scores 1, the others 0;
# see clarc.session.protocol for their order). The other items' options are
# in ascending score: option 1 scores lowest.
protocol: mmse
name:
  en: cognitive screening
  es: cribado cognitivo
  fr: dépistage cognitif
kind: questionnaire
languages: [en, es, fr]
reference: "Modelled on Folstein MF, Folstein SE, McHugh PR. Mini-Mental State. J Psychiatr Res. 1975;12:189-198 (own wording)."

phrases:
  greeting:
    en: "Hello {patient}, I am the assistant robot. Nice to meet you."
    es: "Hola, {patient}. Soy el robot asistente. Encantado de conocerle."
    fr: "Bonjour {patient}, je suis le robot assistant. Enchanté de vous rencontrer."
  intro:
    en: "Now I am going to ask you some questions to exercise your memory and attention. Some are easy and some are harder: just do your best. I will read possible answers. You can say the number of your answer, or touch it on the screen."
    es: "Ahora le voy a hacer unas preguntas para ejercitar la memoria y la atención. Algunas son fáciles y otras más difíciles: hágalo lo mejor que pueda. Le leeré posibles respuestas. Puede decir el número de su respuesta, o tocarla en la pantalla."
    fr: "Maintenant, je vais vous poser quelques questions pour exercer votre mémoire et votre attention. Certaines sont faciles, d'autres plus difficiles : faites de votre mieux. Je vais lire des réponses possibles. Vous pouvez dire le numéro de votre réponse, ou la toucher sur l'écran."
  options:
    en: "The answers are: {options}."
    es: "Las respuestas son: {options}."
    fr: "Les réponses sont : {options}."
  describe:
    en: "Let me explain. {question} Take your time, there is no hurry. The answers are: {options}. Say the number, or touch the answer on the screen."
    es: "Se lo explico. {question} Tómese su tiempo, no hay prisa. Las respuestas son: {options}. Diga el número, o toque la respuesta en la pantalla."
    fr: "Je vous explique. {question} Prenez votre temps, rien ne presse. Les réponses sont : {options}. Dites le numéro, ou touchez la réponse sur l'écran."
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

# Up to twelve: the month item reads twelve options.
numbers:
  en: [one, two, three, four, five, six, seven, eight, nine, ten, eleven, twelve]
  es: [uno, dos, tres, cuatro, cinco, seis, siete, ocho, nueve, diez, once, doce]
  fr: [un, deux, trois, quatre, cinq, six, sept, huit, neuf, dix, onze, douze]

# The candidate answers of the open items, in the order they are read.
# weekday: Monday first; season: spring, summer, autumn, winter.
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
  # The session's place and the first three of these that differ from it.
  city:
    en: [Madrid, Barcelona, Seville, Valencia, Paris]
    es: [Madrid, Barcelona, Sevilla, Valencia, París]
    fr: [Madrid, Barcelone, Séville, Valence, Paris]

items:
  # -- orientation (1 point each)
  - id: weekday
    text: {en: "What day of the week is it today?", es: "¿Qué día de la semana es hoy?", fr: "Quel jour de la semaine sommes-nous ?"}
    check: weekday
  - id: date
    text: {en: "What day of the month is it today?", es: "¿A qué día del mes estamos?", fr: "Quel jour du mois sommes-nous ?"}
    check: date
  - id: month
    text: {en: "What month are we in?", es: "¿En qué mes estamos?", fr: "En quel mois sommes-nous ?"}
    check: month
  - id: year
    text: {en: "What year is it?", es: "¿En qué año estamos?", fr: "En quelle année sommes-nous ?"}
    check: year
  - id: season
    text: {en: "What season of the year is it?", es: "¿En qué estación del año estamos?", fr: "En quelle saison sommes-nous ?"}
    check: season
  - id: city
    text: {en: "What city are we in?", es: "¿En qué ciudad estamos?", fr: "Dans quelle ville sommes-nous ?"}
    check: city

  # -- registration (0-3)
  - id: registration
    text:
      en: "Listen carefully: key, bread, river. Please say these three words back to me, and try to remember them."
      es: "Escuche con atención: llave, pan, río. Repita estas tres palabras, e intente recordarlas."
      fr: "Écoutez bien : clé, pain, rivière. Répétez ces trois mots, et essayez de vous en souvenir."
    options:
      - {score: 0, text: {en: "None of the words", es: "Ninguna palabra", fr: "Aucun mot"}}
      - {score: 1, text: {en: "One word", es: "Una palabra", fr: "Un mot"}}
      - {score: 2, text: {en: "Two words", es: "Dos palabras", fr: "Deux mots"}}
      - {score: 3, text: {en: "All three words", es: "Las tres palabras", fr: "Les trois mots"}}

  # -- attention (0-5)
  - id: attention
    text:
      en: "Please count backwards from one hundred, taking away seven each time, five times: one hundred minus seven, and so on."
      es: "Cuente hacia atrás desde cien, restando siete cada vez, cinco veces: cien menos siete, y así."
      fr: "Comptez à rebours à partir de cent, en retirant sept à chaque fois, cinq fois : cent moins sept, et ainsi de suite."
    options:
      - {score: 0, text: {en: "No correct answer", es: "Ninguna correcta", fr: "Aucune bonne réponse"}}
      - {score: 1, text: {en: "One correct", es: "Una correcta", fr: "Une bonne réponse"}}
      - {score: 2, text: {en: "Two correct", es: "Dos correctas", fr: "Deux bonnes réponses"}}
      - {score: 3, text: {en: "Three correct", es: "Tres correctas", fr: "Trois bonnes réponses"}}
      - {score: 4, text: {en: "Four correct", es: "Cuatro correctas", fr: "Quatre bonnes réponses"}}
      - {score: 5, text: {en: "All five correct", es: "Las cinco correctas", fr: "Les cinq bonnes réponses"}}

  # -- recall (0-3)
  - id: recall
    text:
      en: "Do you remember the three words I said before? Please tell me them."
      es: "¿Recuerda las tres palabras que le dije antes? Dígamelas, por favor."
      fr: "Vous souvenez-vous des trois mots que je vous ai dits tout à l'heure ? Dites-les-moi, s'il vous plaît."
    options:
      - {score: 0, text: {en: "None of the words", es: "Ninguna palabra", fr: "Aucun mot"}}
      - {score: 1, text: {en: "One word", es: "Una palabra", fr: "Un mot"}}
      - {score: 2, text: {en: "Two words", es: "Dos palabras", fr: "Deux mots"}}
      - {score: 3, text: {en: "All three words", es: "Las tres palabras", fr: "Les trois mots"}}

  # -- language (0-2, 0-1)
  - id: naming
    text:
      en: "Look at the screen. I will show you two objects, one after the other. Please tell me what each one is called."
      es: "Mire la pantalla. Le mostraré dos objetos, uno después del otro. Dígame cómo se llama cada uno."
      fr: "Regardez l'écran. Je vais vous montrer deux objets, l'un après l'autre. Dites-moi comment s'appelle chacun."
    options:
      - {score: 0, text: {en: "I could not name them", es: "No pude nombrarlos", fr: "Je n'ai pas pu les nommer"}}
      - {score: 1, text: {en: "I named one", es: "Nombré uno", fr: "J'en ai nommé un"}}
      - {score: 2, text: {en: "I named both", es: "Nombré los dos", fr: "J'ai nommé les deux"}}
  - id: repetition
    text:
      en: "Please repeat after me: the little boat sails across the calm lake."
      es: "Repita después de mí: el barquito cruza el lago tranquilo."
      fr: "Répétez après moi : le petit bateau traverse le lac tranquille."
    options:
      - {score: 0, text: {en: "I could not repeat it", es: "No pude repetirla", fr: "Je n'ai pas pu la répéter"}}
      - {score: 1, text: {en: "I repeated it exactly", es: "La repetí exactamente", fr: "Je l'ai répétée exactement"}}

# min and max are inclusive; the bands cover 0-20.
bands:
  - {min: 0, max: 11, label: {en: possible significant cognitive impairment, es: posible deterioro cognitivo importante, fr: possible trouble cognitif important}}
  - {min: 12, max: 16, label: {en: possible mild cognitive impairment, es: posible deterioro cognitivo leve, fr: possible trouble cognitif léger}}
  - {min: 17, max: 20, label: {en: no cognitive impairment detected, es: sin deterioro cognitivo detectado, fr: pas de trouble cognitif détecté}}
