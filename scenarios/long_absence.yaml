# The patient walks away and does not come back: CLARC calls them back
# several times, then gives up; what was answered is kept and stored as an
# interrupted session for the clinician.
scenario: long-absence
protocol: barthel
patient: {id: P009, name: Luis}
default: {answer: best, by: voice, after: 2s}
events:
  - {at: 40s, leaves_view: 30m}
expect:
  status: interrupted
  skipped: 0
  patient_lost: 1
  items: {feeding: {status: answered}, stairs: {status: not_asked}}
