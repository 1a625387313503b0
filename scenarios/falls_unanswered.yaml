# The patient falls and nobody comes: the test stays paused (nothing more is
# asked) until the session's time limit; it ends interrupted, with the fall
# and the unanswered call in the results, the store and the report.
scenario: falls-unanswered
protocol: barthel
patient: {id: P016, name: Pilar}
default: {answer: best, by: voice, after: 2s}
events:
  - {at: 40s, falls: true}
expect:
  status: interrupted
  answered: 1
  falls: [{time: 40.0, acknowledged: false, acknowledged_at: null}]
  clinician_calls: [{time: 40.0, agent: safety, rule: patient_fell, reason: the patient has fallen}]
  reason: "the test was paused for the clinician (the patient has fallen), who did not acknowledge the call before the session's time limit"
