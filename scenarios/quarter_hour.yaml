# A session as long as the paper's (about a quarter of an hour): a slow,
# hesitant patient who asks for help on every question and answers only
# when the options are read out again, leaves the view twice, and is
# silent on one item.
scenario: quarter-hour
protocol: barthel
patient: {id: P017, name: Isabel}
default: {says: "help", after: 5s, then: {says: "I am not sure", after: 6s, then: {answer: 2, by: voice, after: 7s}}}
items:
  stairs: {silent: true}
events:
  - {at: 5m, leaves_view: 1m30s}
  - {at: 11m, leaves_view: 1m}
expect:
  status: done
  answered: 9
  skipped: 1
  patient_lost: 2
  clinician_called: false
  items:
    feeding: {option: 2, score: 5, tries: 2}
    stairs:  {status: skipped}
