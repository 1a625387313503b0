# Two unanswered items: CLARC calls the clinician, then goes on with the test.
scenario: two-skipped-calls-clinician
protocol: barthel
patient: {id: P003, name: Manuel}
default: {answer: 2, by: voice, after: 2s}
items:
  grooming: {silent: true}
  bowels:   {silent: true}
expect:
  status: done
  answered: 8
  skipped: 2
  clinician_called: true
  items: {grooming: {status: skipped}, bowels: {status: skipped}, stairs: {status: answered, option: 2}}
