# A relative standing by answers some questions for the patient; the
# results say which.
scenario: relative-answers
protocol: barthel
patient: {id: P008, name: Dolores}
default: {answer: 2, by: voice, after: 2s}
items:
  stairs:   {answer: 1, by: voice, who: relative}
events:
  - {at: 20s, relative_answers: 40s}
expect:
  status: done
  answered: 10
  items:
    feeding: {who: relative}
    stairs:  {who: relative, option: 1, score: 0}
    mobility: {option: 2}
