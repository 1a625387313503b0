# The Barthel index of activities of daily living (Mahoney & Barthel, 1965), 0-100.
#
# Options are listed in ascending score: option 1 scores lowest. The wording
# is what the robot says to the patient; it is read by clarc.session.protocol.
protocol: barthel
name:
  en: Barthel index
  es: Índice de Barthel
  fr: Indice de Barthel
kind: questionnaire
languages: [en, es, fr]
reference: "Mahoney FI, Barthel DW. Functional evaluation: the Barthel Index. Md State Med J. 1965;14:61-65."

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
        text: {en: "I need some help, for example to cut food", es: "Necesito algo de ayuda, por ejemplo para cortar la comida", fr: "J'ai besoin d'un peu d'aide, par exemple pour couper les aliments"}
      - score: 10
        text: {en: "I eat on my own", es: "Como sin ayuda", fr: "Je mange sans aide"}

  - id: bathing
    text:
      en: "Can you take a bath or a shower on your own?"
      es: "¿Puede bañarse o ducharse sin ayuda?"
      fr: "Pouvez-vous prendre un bain ou une douche sans aide ?"
    options:
      - score: 0
        text: {en: "I need help to wash myself", es: "Necesito ayuda para lavarme", fr: "J'ai besoin d'aide pour me laver"}
      - score: 5
        text: {en: "I wash myself without help", es: "Me lavo sin ayuda", fr: "Je me lave sans aide"}

  - id: grooming
    text:
      en: "Can you wash your face, comb your hair, and shave or put on make-up on your own?"
      es: "¿Puede lavarse la cara, peinarse, y afeitarse o maquillarse sin ayuda?"
      fr: "Pouvez-vous vous laver le visage, vous coiffer, et vous raser ou vous maquiller sans aide ?"
    options:
      - score: 0
        text: {en: "I need help with that", es: "Necesito ayuda para eso", fr: "J'ai besoin d'aide pour cela"}
      - score: 5
        text: {en: "I do it on my own", es: "Lo hago sin ayuda", fr: "Je le fais sans aide"}

  - id: dressing
    text:
      en: "Do you need help to get dressed?"
      es: "¿Necesita ayuda para vestirse?"
      fr: "Avez-vous besoin d'aide pour vous habiller ?"
    options:
      - score: 0
        text: {en: "I cannot get dressed on my own", es: "No puedo vestirme sin ayuda", fr: "Je ne peux pas m'habiller sans aide"}
      - score: 5
        text: {en: "I need help with some things, like buttons", es: "Necesito ayuda con algunas cosas, como los botones", fr: "J'ai besoin d'aide pour certaines choses, comme les boutons"}
      - score: 10
        text: {en: "I get dressed on my own, buttons and zips too", es: "Me visto sin ayuda, también botones y cremalleras", fr: "Je m'habille sans aide, boutons et fermetures compris"}

  - id: bowels
    text:
      en: "Can you control your bowels?"
      es: "¿Controla usted las deposiciones?"
      fr: "Contrôlez-vous vos selles ?"
    options:
      - score: 0
        text: {en: "I often have accidents, or I need enemas", es: "A menudo tengo escapes, o necesito enemas", fr: "J'ai souvent des fuites, ou j'ai besoin de lavements"}
      - score: 5
        text: {en: "I have an accident now and then", es: "Tengo algún escape de vez en cuando", fr: "J'ai une fuite de temps en temps"}
      - score: 10
        text: {en: "I have no accidents", es: "No tengo escapes", fr: "Je n'ai pas de fuites"}

  - id: bladder
    text:
      en: "Can you control your bladder?"
      es: "¿Controla usted la orina?"
      fr: "Contrôlez-vous votre vessie ?"
    options:
      - score: 0
        text: {en: "I often have accidents, or I have a catheter I cannot manage", es: "A menudo tengo escapes, o llevo una sonda que no sé manejar", fr: "J'ai souvent des fuites, ou j'ai une sonde que je ne sais pas gérer"}
      - score: 5
        text: {en: "I have an accident now and then", es: "Tengo algún escape de vez en cuando", fr: "J'ai une fuite de temps en temps"}
      - score: 10
        text: {en: "I have no accidents", es: "No tengo escapes", fr: "Je n'ai pas de fuites"}

  - id: toilet_use
    text:
      en: "Do you need help to use the toilet?"
      es: "¿Necesita ayuda para usar el inodoro?"
      fr: "Avez-vous besoin d'aide pour aller aux toilettes ?"
    options:
      - score: 0
        text: {en: "I cannot use the toilet on my own", es: "No puedo usar el inodoro sin ayuda", fr: "Je ne peux pas aller aux toilettes sans aide"}
      - score: 5
        text: {en: "I need some help, but I can do some things myself", es: "Necesito algo de ayuda, pero hago algunas cosas yo solo", fr: "J'ai besoin d'un peu d'aide, mais je me débrouille en partie"}
      - score: 10
        text: {en: "I use the toilet on my own", es: "Uso el inodoro sin ayuda", fr: "J'y vais sans aide"}

  - id: transfers
    text:
      en: "Can you get from the bed to a chair and back?"
      es: "¿Puede pasar de la cama a una silla y volver?"
      fr: "Pouvez-vous passer du lit à une chaise et revenir ?"
    options:
      - score: 0
        text: {en: "I cannot, even sitting up is hard for me", es: "No puedo, incluso sentarme me cuesta", fr: "Je ne peux pas, même m'asseoir est difficile"}
      - score: 5
        text: {en: "I can sit up, but I need a lot of help to move", es: "Puedo sentarme, pero necesito mucha ayuda para pasar", fr: "Je peux m'asseoir, mais j'ai besoin de beaucoup d'aide pour passer"}
      - score: 10
        text: {en: "I need a little help, or someone to guide me", es: "Necesito un poco de ayuda, o que alguien me guíe", fr: "J'ai besoin d'un peu d'aide, ou d'être guidé"}
      - score: 15
        text: {en: "I do it on my own", es: "Lo hago sin ayuda", fr: "Je le fais sans aide"}

  - id: mobility
    text:
      en: "How do you get around on a flat floor?"
      es: "¿Cómo se desplaza por un suelo llano?"
      fr: "Comment vous déplacez-vous sur un sol plat ?"
    options:
      - score: 0
        text: {en: "I cannot walk, or only a few steps", es: "No puedo caminar, o solo unos pasos", fr: "Je ne peux pas marcher, ou seulement quelques pas"}
      - score: 5
        text: {en: "I move on my own in a wheelchair", es: "Me muevo sin ayuda en silla de ruedas", fr: "Je me déplace sans aide en fauteuil roulant"}
      - score: 10
        text: {en: "I walk with the help of another person", es: "Camino con la ayuda de otra persona", fr: "Je marche avec l'aide d'une autre personne"}
      - score: 15
        text: {en: "I walk on my own, maybe with a stick or a walker", es: "Camino sin ayuda, quizá con bastón o andador", fr: "Je marche sans aide, parfois avec une canne ou un déambulateur"}

  - id: stairs
    text:
      en: "Can you go up and down stairs?"
      es: "¿Puede subir y bajar escaleras?"
      fr: "Pouvez-vous monter et descendre les escaliers ?"
    options:
      - score: 0
        text: {en: "I cannot use stairs", es: "No puedo usar las escaleras", fr: "Je ne peux pas prendre les escaliers"}
      - score: 5
        text: {en: "I need help to use stairs", es: "Necesito ayuda para usar las escaleras", fr: "J'ai besoin d'aide pour les escaliers"}
      - score: 10
        text: {en: "I go up and down on my own", es: "Subo y bajo sin ayuda", fr: "Je monte et je descends sans aide"}

# min and max are inclusive; the bands cover 0-100.
bands:
  - {min: 0, max: 20, label: {en: total dependency, es: dependencia total, fr: dépendance totale}}
  - {min: 21, max: 60, label: {en: severe dependency, es: dependencia grave, fr: dépendance sévère}}
  - {min: 61, max: 90, label: {en: moderate dependency, es: dependencia moderada, fr: dépendance modérée}}
  - {min: 91, max: 99, label: {en: slight dependency, es: dependencia leve, fr: dépendance légère}}
  - {min: 100, max: 100, label: {en: independent, es: independiente, fr: indépendant}}
