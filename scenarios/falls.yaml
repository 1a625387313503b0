# The patient falls during the Barthel index: the Safety agent sees it on the
# body tracker, calls the clinician at once and pauses the test (nothing more
# is asked); the clinician comes 80 s later and acknowledges the call; the
# patient is back on the chair and the question in hand is asked again.
scenario: falls
protocol: barthel
patient: {id: P015, name: Rosa}
default: {answer: best, by: voice, after: 2s}
events:
  - {at: 40s, falls: true}
  - {at: 2m, clinician_ack: true}
expect:
  status: done
  answered: 10
  clinician_called: true
  falls: [{time: 40.0, acknowledged: true, acknowledged_at: 120.0}]
