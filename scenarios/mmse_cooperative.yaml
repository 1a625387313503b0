# The cognitive screening, asked without cues: the patient answers every open
# question right in their own words (the session's date and the clinic's
# place: clarc.session.protocol.open.SITES), names the pictures on the panel,
# closes the eyes on reading the panel, does the three stages of the command
# in front of the body tracker and copies the pentagons on the tablet: the
# robot scores 29 of the 30 points; the sentence written waits for the
# clinician's review (1 point), so the total is not interpreted yet.
scenario: mmse-cooperative
protocol: mmse
patient: {id: P012, name: Teresa}
default: {answer: best, by: voice, after: 3s}
expect:
  status: done
  skipped: 0
  total: 29
  max_total: 30
  pending_review: 1
  band: null
  items:
    registration: {score: 3, heard: key bread river}
    attention: {score: 5}
    naming: {score: 2, pictures: [pencil, watch]}
    command: {score: 3, by: body, seen: "took the paper in the right hand, folded it, put it on the floor"}
    reading: {score: 1, by: camera, seen: closed the eyes}
    copying: {score: 1, by: tablet, drawing: drawings/copying.png}
    writing: {status: pending_review, score: null, max_score: 1, drawing: drawings/writing.png}
