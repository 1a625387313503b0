# A patient who answers every question by voice, two seconds after it is asked.
scenario: cooperative
description: every item answered by voice at the first try
protocol: barthel
lang: en
patient: {id: P001, name: Carlos}
default: {answer: 3, by: voice, after: 2s}
items:
  bathing:   {answer: 2, by: voice}
  grooming:  {answer: 2, by: voice}
  transfers: {answer: 4, by: voice}
  mobility:  {answer: 3, by: voice}
expect:
  status: done
  total: 95
  answered: 10
  skipped: 0
  clinician_called: false
  patient_lost: 0
  items: {feeding: {status: answered, option: 3, score: 10, by: voice, tries: 1},
          mobility: {status: answered, option: 3, score: 10, by: voice, tries: 1}}
