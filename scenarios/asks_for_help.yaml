# The patient asks for help and for a repeat: CLARC explains the options
# (no try is lost), then the patient answers. A second request on the same
# item gets no second explanation: the robot waits, then repeats the options.
scenario: asks-for-help
protocol: barthel
patient: {id: P006, name: Pilar}
default: {answer: best, by: voice, after: 2s}
items:
  feeding:  {says: "help", then: {answer: 2, by: voice}}
  dressing: {command: repeat, then: {answer: 1, by: touch}}
  stairs:   {says: "help", then: {says: "help", then: {answer: 3}}}   # one explanation, then the options
expect:
  status: done
  answered: 10
  skipped: 0
  total: 85
  items:
    feeding:  {option: 2, score: 5, tries: 1}
    dressing: {option: 1, score: 0, by: touch, tries: 1}
    stairs:   {option: 3, score: 10, tries: 2}
