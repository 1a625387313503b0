# The DESIGN scenario's contingencies, in Spanish.
scenario: espanol
protocol: barthel
lang: es
patient: {id: P010, name: Carmen}
default: {answer: 2, by: voice, after: 2s}
items:
  grooming: {silent: true}
  dressing: {says: "ayuda", then: {answer: 3, by: voice}}
  bowels:   {says: "plátano", then: {answer: 1, by: touch}}
expect:
  status: done
  lang: es
  answered: 9
  skipped: 1
  items:
    grooming: {status: skipped}
    dressing: {option: 3, score: 10, tries: 1}
    bowels:   {option: 1, score: 0, by: touch, tries: 2}
