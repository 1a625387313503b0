# The Safety agent: a patient on the floor comes before the test. It watches
# the patient's posture (the HMC agent writes it from the body tracker), calls
# the clinician at once and pauses the test: PELEA asks nothing more until
# the clinician has acknowledged the call (a scenario's clinician_ack, or
# `clarc sessions ack SESSION`); then the question in hand is asked again.
agent: safety
rules:
  - name: patient_fell
    description: the patient is on the floor; call the clinician at once and pause the test
    match:
      nodes: {person: person, test: test, robot: robot, clinician: clinician}
      where: "$person.posture == 'fallen' and $test.paused != true"
    action: call_clinician(reason='the patient has fallen')
    after:
      - "test {paused: true, paused_because: 'the patient has fallen', acknowledged: false}"
      - "robot -calls-> clinician {reason: 'the patient has fallen'}"  # noqa: C401 (PELEA calls for other reasons)

  - name: clinician_acknowledged
    description: the clinician has seen the call; the test goes on, the question in hand asked again
    match:
      nodes: {test: test, person: person, answer: {type: status, name: answer}}
      where: "$test.paused == true and $test.acknowledged == true and $person.posture != 'fallen'"
    after:
      - "test {paused: false, paused_because: '', acknowledged: false}"
      - "!person -waiting-> answer"  # noqa: C401 (answers: voice, touch, tablet)
      - "!person -none-> answer"  # noqa: C401
      - "!person -got-> answer"  # noqa: C401
