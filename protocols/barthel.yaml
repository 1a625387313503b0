# The Barthel index of activities of daily living, 0-100: ten items, scored
# 0, 5, 10 or 15 as below.
#
# Sources of the items, scores and criteria:
#   Mahoney FI, Barthel DW. Functional evaluation: the Barthel Index.
#     Md State Med J. 1965;14:61-65 (the original index and its scoring notes).
#   Collin C, Wade DT, Davies S, Horne V. The Barthel ADL Index: a reliability
#     study. Int Disabil Stud. 1988;10(2):61-63 (the widely used 10-item form).
# The option and question wording here is CLARC's own, written for the robot
# to read aloud and show on the screen in plain first-person sentences; it
# follows the published criteria but does not reproduce the published text.
# Mobility is on level ground; 50 yards is about 45 metres (es/fr say metres).
#
# Options are listed in ascending score: option 1 scores lowest. The wording
# is what the robot says to the patient; it is read by clarc.session.protocol.
# A patient may also answer by saying an option's words, or the words before
# its first comma: keep those different between the options of an item, and
# unlike the help words ("I need help", "necesito ayuda", "j'ai besoin d'aide").
protocol: barthel
name:
  en: Barthel index
  es: Índice de Barthel
  fr: Indice de Barthel
kind: questionnaire
languages: [en, es, fr]
reference: "Mahoney FI, Barthel DW. Functional evaluation: the Barthel Index. Md State Med J. 1965;14:61-65. Scored as in Collin C, Wade DT, Davies S, Horne V. The Barthel ADL Index: a reliability study. Int Disabil Stud. 1988;10(2):61-63."

phrases:
  greeting:
    en: "Hello {patient}, I am the assistant robot. Nice to meet you."
    es: "Hola, {patient}. Soy el robot asistente. Encantado de conocerle."
    fr: "Bonjour {patient}, je suis le robot assistant. Enchanté de vous rencontrer."
  intro:
    en: "I am going to ask you some questions about your daily activities. For each question I will read some answers. You can say the number of your answer, or touch it on the screen."
    es: "Le voy a hacer unas preguntas sobre sus actividades diarias. En cada pregunta le leeré algunas respuestas. Puede decir el número de su respuesta, o tocarla en la pantalla."
    fr: "Je vais vous poser quelques questions sur vos activités de tous les jours. Pour chaque question, je vais lire des réponses. Vous pouvez dire le numéro de votre réponse, ou la toucher sur l'écran."
  options:
    en: "The answers are: {options}."
    es: "Las respuestas son: {options}."
    fr: "Les réponses sont : {options}."
  describe:
    en: "Let me explain. {question} Choose the answer closest to what you do on a normal day. The answers are: {options}. Say the number, or touch the answer on the screen."
    es: "Se lo explico. {question} Elija la respuesta que más se parezca a lo que hace en un día normal. Las respuestas son: {options}. Diga el número, o toque la respuesta en la pantalla."
    fr: "Je vous explique. {question} Choisissez la réponse la plus proche de ce que vous faites un jour normal. Les réponses sont : {options}. Dites le numéro, ou touchez la réponse sur l'écran."
  call_back:
    en: "{patient}, please come back in front of me."
    es: "{patient}, por favor, vuelva delante de mí."
    fr: "{patient}, revenez devant moi, s'il vous plaît."
  goodbye:
    en: "Thank you, {patient}. We have finished. Goodbye!"
    es: "Gracias, {patient}. Hemos terminado. ¡Adiós!"
    fr: "Merci, {patient}. Nous avons terminé. Au revoir !"
  notify:
    en: "{patient} has finished the {protocol}: {total} of {max_total} points."
    es: "{patient} ha terminado el {protocol}: {total} de {max_total} puntos."
    fr: "{patient} a terminé l'{protocol} : {total} sur {max_total} points."

numbers:
  en: [one, two, three, four, five, six]
  es: [uno, dos, tres, cuatro, cinco, seis]
  fr: [un, deux, trois, quatre, cinq, six]

items:
  - id: feeding
    text:
      en: "Do you need help to eat?"
      es: "¿Necesita ayuda para comer?"
      fr: "Avez-vous besoin d'aide pour manger ?"
    options:
      - score: 0
        text: {en: "I cannot eat on my own", es: "No puedo comer sin ayuda", fr: "Je ne peux pas manger sans aide"}
      - score: 5
        text: {en: "I need help to cut food or spread butter, or soft food", es: "Necesito ayuda para cortar la comida o untar mantequilla, o comida blanda", fr: "J'ai besoin d'aide pour couper ou tartiner, ou de repas mous"}
      - score: 10
        text: {en: "I eat on my own", es: "Como sin ayuda", fr: "Je mange sans aide"}

  - id: bathing
    text:
      en: "Can you take a bath or a shower on your own?"
      es: "¿Puede bañarse o ducharse sin ayuda?"
      fr: "Pouvez-vous prendre un bain ou une douche sans aide ?"
    options:
      - score: 0
        text: {en: "I need help to bathe", es: "Necesito ayuda para bañarme", fr: "J'ai besoin d'aide pour me laver"}
      - score: 5
        text: {en: "I bathe or shower alone", es: "Me baño o me ducho sin nadie que me ayude", fr: "Je prends mon bain ou ma douche sans personne pour m'aider"}

  - id: grooming
    text:
      en: "Can you wash your face, brush your hair and teeth, and shave or put on make-up on your own?"
      es: "¿Puede lavarse la cara, peinarse, lavarse los dientes y afeitarse o maquillarse sin ayuda?"
      fr: "Pouvez-vous vous laver le visage, vous coiffer, vous brosser les dents et vous raser ou vous maquiller sans aide ?"
    options:
      - score: 0
        text: {en: "I need help with that", es: "Necesito ayuda para eso", fr: "J'ai besoin d'aide pour cela"}
      - score: 5
        text: {en: "I do it all myself, if my things are ready", es: "Lo hago todo sin ayuda, si tengo mis cosas preparadas", fr: "Je fais tout sans aide, si mes affaires sont prêtes"}

  - id: dressing
    text:
      en: "Do you need help to get dressed?"
      es: "¿Necesita ayuda para vestirse?"
      fr: "Avez-vous besoin d'aide pour vous habiller ?"
    options:
      - score: 0
        text: {en: "Someone has to dress me", es: "Otra persona tiene que vestirme", fr: "Quelqu'un doit m'habiller"}
      - score: 5
        text: {en: "I do about half myself and need help with the rest", es: "Hago más o menos la mitad y necesito ayuda con el resto", fr: "Je fais à peu près la moitié et j'ai besoin d'aide pour le reste"}
      - score: 10
        text: {en: "I dress on my own, including buttons, zips and laces", es: "Me visto sin ayuda, también botones, cremalleras y cordones", fr: "Je m'habille sans aide, y compris boutons, fermetures éclair et lacets"}

  - id: bowels
    text:
      en: "Can you control your bowels?"
      es: "¿Controla usted las deposiciones?"
      fr: "Contrôlez-vous vos selles ?"
    options:
      - score: 0
        text: {en: "I often have accidents, or I need enemas", es: "A menudo tengo escapes, o necesito enemas", fr: "J'ai souvent des fuites, ou j'ai besoin de lavements"}
      - score: 5
        text: {en: "I have an accident once a week at most", es: "Tengo algún escape, como mucho una vez por semana", fr: "J'ai une fuite une fois par semaine au plus"}
      - score: 10
        text: {en: "I have no accidents, and can use an enema myself", es: "No tengo escapes, y puedo ponerme un supositorio sin ayuda", fr: "Je n'ai pas de fuites, et je peux me mettre un suppositoire sans aide"}

  - id: bladder
    text:
      en: "Can you control your bladder?"
      es: "¿Controla usted la orina?"
      fr: "Contrôlez-vous votre vessie ?"
    options:
      - score: 0
        text: {en: "I often have accidents, or I have a catheter I cannot manage", es: "A menudo tengo escapes, o llevo una sonda que no sé manejar", fr: "J'ai souvent des fuites, ou j'ai une sonde que je ne sais pas gérer"}
      - score: 5
        text: {en: "I have an accident once a day at most", es: "Tengo algún escape, como mucho uno al día", fr: "J'ai une fuite une fois par jour au plus"}
      - score: 10
        text: {en: "I have no accidents, and manage any device myself", es: "No tengo escapes, y manejo sin ayuda cualquier dispositivo", fr: "Je n'ai pas de fuites, et je gère tout appareil sans aide"}

  - id: toilet_use
    text:
      en: "Do you need help to use the toilet?"
      es: "¿Necesita ayuda para usar el inodoro?"
      fr: "Avez-vous besoin d'aide pour aller aux toilettes ?"
    options:
      - score: 0
        text: {en: "I depend on others to use the toilet", es: "Dependo de otros para usar el inodoro", fr: "Je dépends des autres pour aller aux toilettes"}
      - score: 5
        text: {en: "I need some help, but I can do some things myself", es: "Necesito algo de ayuda, pero hago algunas cosas por mi cuenta", fr: "J'ai besoin d'un peu d'aide, mais je me débrouille en partie"}
      - score: 10
        text: {en: "I use the toilet alone, getting on and off, dressing and wiping", es: "Uso el inodoro sin ayuda, también para sentarme, levantarme, vestirme y limpiarme", fr: "J'y vais sans aide, y compris pour m'asseoir, me relever, me rhabiller et m'essuyer"}

  - id: transfers
    text:
      en: "Can you get from the bed to a chair and back?"
      es: "¿Puede pasar de la cama a una silla y volver?"
      fr: "Pouvez-vous passer du lit à une chaise et revenir ?"
    options:
      - score: 0
        text: {en: "I cannot, not even sit without support", es: "No puedo, ni siquiera sentarme sin apoyo", fr: "Je ne peux pas, pas même m'asseoir sans appui"}
      - score: 5
        text: {en: "I can sit up, but one or two people must lift me", es: "Puedo sentarme, pero una o dos personas tienen que levantarme", fr: "Je peux m'asseoir, mais une ou deux personnes doivent me soulever"}
      - score: 10
        text: {en: "I need a little help, or someone to guide me", es: "Necesito un poco de ayuda, o que alguien me guíe", fr: "J'ai besoin d'un peu d'aide, ou que quelqu'un me guide"}
      - score: 15
        text: {en: "I do it on my own", es: "Lo hago sin ayuda", fr: "Je le fais sans aide"}

  # On level ground, for 50 yards (about 45 metres) or more: the question
  # says the distance, which holds for every option. The wheelchair option
  # is only for someone who cannot walk, and its wording says so.
  - id: mobility
    text:
      en: "How do you get around on a flat floor, for 50 yards or more?"
      es: "¿Cómo se desplaza por un suelo llano, a lo largo de 45 metros o más?"
      fr: "Comment vous déplacez-vous sur un sol plat, sur 45 mètres ou plus ?"
    options:
      - score: 0
        text: {en: "I cannot get around, or not that far", es: "No puedo desplazarme, o no llego tan lejos", fr: "Je ne peux pas me déplacer, ou pas aussi loin"}
      - score: 5
        text: {en: "I cannot walk, but use a wheelchair alone, corners too", es: "No puedo caminar, pero voy sin ayuda en silla de ruedas, también en las esquinas", fr: "Je ne peux pas marcher, mais je vais sans aide en fauteuil roulant, virages compris"}
      - score: 10
        text: {en: "I walk with one person helping or guiding me", es: "Camino con una persona que me ayuda o me guía", fr: "Je marche avec une personne qui m'aide ou me guide"}
      - score: 15
        text: {en: "I walk on my own, maybe with an aid such as a stick", es: "Camino sin ayuda de nadie, quizá con un bastón", fr: "Je marche sans aide, parfois avec une canne"}

  - id: stairs
    text:
      en: "Can you go up and down stairs?"
      es: "¿Puede subir y bajar escaleras?"
      fr: "Pouvez-vous monter et descendre les escaliers ?"
    options:
      - score: 0
        text: {en: "I cannot use stairs", es: "No puedo usar las escaleras", fr: "Je ne peux pas prendre les escaliers"}
      - score: 5
        text: {en: "I need someone to help me, guide me or carry my stick", es: "Necesito que alguien me ayude, me guíe o me lleve el bastón", fr: "J'ai besoin que quelqu'un m'aide, me guide ou porte ma canne"}
      - score: 10
        text: {en: "I go up and down on my own", es: "Subo y bajo sin ayuda", fr: "Je monte et je descends sans aide"}

# min and max are inclusive; the bands cover 0-100 (the usual grading, Shah et al. 1989).
bands:
  - {min: 0, max: 20, label: {en: total dependency, es: dependencia total, fr: dépendance totale}, source: "Shah S, Vanclay F, Cooper B. Improving the sensitivity of the Barthel Index for stroke rehabilitation. J Clin Epidemiol. 1989;42:703-709 (grading of the total)"}
  - {min: 21, max: 60, label: {en: severe dependency, es: dependencia grave, fr: dépendance sévère}, source: "Shah S, Vanclay F, Cooper B. Improving the sensitivity of the Barthel Index for stroke rehabilitation. J Clin Epidemiol. 1989;42:703-709 (grading of the total)"}
  - {min: 61, max: 90, label: {en: moderate dependency, es: dependencia moderada, fr: dépendance modérée}, source: "Shah S, Vanclay F, Cooper B. Improving the sensitivity of the Barthel Index for stroke rehabilitation. J Clin Epidemiol. 1989;42:703-709 (grading of the total)"}
  - {min: 91, max: 99, label: {en: slight dependency, es: dependencia leve, fr: dépendance légère}, source: "Shah S, Vanclay F, Cooper B. Improving the sensitivity of the Barthel Index for stroke rehabilitation. J Clin Epidemiol. 1989;42:703-709 (grading of the total)"}
  - {min: 100, max: 100, label: {en: independent, es: independiente, fr: indépendant}, source: "Shah S, Vanclay F, Cooper B. Improving the sensitivity of the Barthel Index for stroke rehabilitation. J Clin Epidemiol. 1989;42:703-709 (grading of the total)"}
