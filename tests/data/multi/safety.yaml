# Safety: a fall cuts off what the robot is saying and calls the clinician.
agent: safety
rules:
  - name: patient_fell
    match:
      nodes: {person: person, test: test, part: test_part, robot: robot, clinician: clinician}
      edges: ["test -is_in-> part"]
      where: "$person.posture == 'fallen' and $test.paused != true"
    action: call_clinician(reason='the patient has fallen')
    after:
      - "test {paused: true}"
      - "test -is_in-> part {text: ''}"
      - "robot -calls-> clinician {reason: 'the patient has fallen'}"

  - name: greet
    on: hello()
    match: {nodes: {robot: robot}}
    action: note(text='greeted')
