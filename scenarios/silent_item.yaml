# One item the patient never answers: asked, repeated with its options, skipped.
scenario: silent-item
protocol: barthel
patient: {id: P002, name: Elena}
default: {answer: best, by: voice, after: 3s}
items:
  stairs: {silent: true}
expect:
  status: done
  total: 90
  answered: 9
  skipped: 1
  clinician_called: false
  items: {stairs: {status: skipped, score: null, tries: 2}}
