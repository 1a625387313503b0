# The cognitive screening, asked without cues: the patient answers every open
# question right in their own words (the session's date and the clinic's
# place: clarc.session.protocol.open.SITES). The robot scores 24 of the 30 points;
# the command, reading, writing and copying wait for the clinician's review.
scenario: mmse-cooperative
protocol: mmse
patient: {id: P012, name: Teresa}
default: {answer: best, by: voice, after: 3s}
expect:
  status: done
  skipped: 0
  total: 24
  max_total: 30
  pending_review: 4
  band: null
  items:
    registration: {score: 3, heard: key bread river}
    attention: {score: 5}
    command: {status: pending_review, score: null, max_score: 3}
