# A test protocol: orientation items asked as multiple choice (check:), the
# options built from the session's date and place (clarc.session.protocol.answers).
protocol: orientation_choice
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

bands:
  - {min: 0, max: 3, label: {en: low, es: bajo, fr: bas}}
  - {min: 4, max: 6, label: {en: high, es: alto, fr: haut}}
