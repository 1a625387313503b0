# DESIGN.md's scenario: a late touch answer, a silent item, a request for
# help, a misheard word, and the patient leaving the camera's view.
scenario: leaves-then-returns
protocol: barthel
lang: en
patient: {id: P001, name: Carlos}
default: {answer: 3, by: voice, after: 2s}   # items not listed below
items:
  feeding:  {answer: 3, by: voice, after: 2s}
  bathing:  {answer: 1, by: touch, after: 14s}   # answers after the first timeout
  grooming: {silent: true}                        # never answers: skipped
  dressing: {says: "help", then: {answer: 2, by: voice}}
  bowels:   {says: "banana", then: {answer: 3, by: tablet}}   # misheard first
events:
  - {at: 4m, leaves_view: 30s}                    # out of the camera's view, then back
expect:
  status: done
  answered: 9
  skipped: 1
  patient_lost: 1
  clinician_called: false
  items:
    bathing:  {status: answered, option: 1, score: 0, by: touch, tries: 2}
    grooming: {status: skipped, option: null, score: null, by: null, tries: 2}
    dressing: {status: answered, option: 2, score: 5, by: voice, tries: 1}
    bowels:   {status: answered, option: 3, score: 10, by: tablet, tries: 2}
