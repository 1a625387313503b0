# A one-question protocol with short sentences, for running a session on
# the wall clock in the tests (a few seconds of real speech).
protocol: quick
name: {en: Quick check, es: Prueba breve, fr: Test rapide}
kind: questionnaire
languages: [en, es, fr]
phrases:
  greeting: {en: "Hi {patient}.", es: "Hola {patient}.", fr: "Salut {patient}."}
  intro: {en: "One question.", es: "Una pregunta.", fr: "Une question."}
  options: {en: "{options}.", es: "{options}.", fr: "{options}."}
  describe: {en: "{question} {options}.", es: "{question} {options}.", fr: "{question} {options}."}
  call_back: {en: "Come back.", es: "Vuelva.", fr: "Revenez."}
  goodbye: {en: "Bye.", es: "Adiós.", fr: "Au revoir."}
  notify: {en: "{total} of {max_total}.", es: "{total} de {max_total}.", fr: "{total} sur {max_total}."}
numbers:
  en: [one, two]
  es: [uno, dos]
  fr: [un, deux]
items:
  - id: walks
    text: {en: "Do you walk?", es: "¿Camina?", fr: "Marchez-vous ?"}
    options:
      - {score: 0, text: {en: "no", es: "no", fr: "non"}}
      - {score: 1, text: {en: "yes", es: "sí", fr: "oui"}}
bands:
  - {min: 0, max: 0, label: {en: does not walk, es: no camina, fr: ne marche pas}}
  - {min: 1, max: 1, label: {en: walks, es: camina, fr: marche}}
