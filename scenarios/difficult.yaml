# A hard session, as long as a real one (about a quarter of an hour): a
# patient who asks for help, answers late, is misheard, stays silent twice,
# leaves the camera's view twice, and whose daughter answers two questions.
scenario: difficult
protocol: barthel
patient: {id: P013, name: Francisco}
clinician: {id: C002, name: Dr. Ruiz}
default: {says: "help", then: {answer: 2, by: voice, after: 12s}}
items:
  feeding:   {says: "help", then: {says: "help", then: {answer: 3, by: touch, after: 5s}}}
  grooming:  {silent: true}
  bowels:    {says: "banana", then: {answer: 1, by: tablet, after: 6s}}
  bladder:   {silent: true}
  stairs:    {says: "help", then: {answer: 1, by: voice, who: relative}}
events:
  - {at: 3m, leaves_view: 40s}
  - {at: 9m, leaves_view: 1m}
  - {at: 11m, relative_answers: 1m}
expect:
  status: done
  answered: 8
  skipped: 2
  clinician_called: true
  patient_lost: 2
  items:
    feeding:  {option: 3, by: touch}
    grooming: {status: skipped}
    bladder:  {status: skipped}
    bowels:   {option: 1, by: tablet, tries: 2}
    stairs:   {option: 1, who: relative}
