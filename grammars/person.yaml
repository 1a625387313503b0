# The Person agent: keeps "is the patient with the robot?" up to date from
# what vision sees (its perception also updates the person's RT and distance).
agent: person
rules:
  - name: person_found
    description: the patient came back into view
    on: person_seen(distance=$d)
    match: {nodes: {robot: robot, person: person}}
    before: ["robot -lost-> person"]
    after: ["robot -is_with-> person", "person {visible: true, distance: $d}"]

  - name: person_spotted
    description: the patient the robot was looking for is in view
    on: person_seen(distance=$d)
    match: {nodes: {robot: robot, person: person}}
    before: ["robot -searching-> person"]
    after: ["robot -is_with-> person", "person {visible: true, distance: $d}"]

  - name: person_left
    description: the patient left the field of view
    on: person_lost()
    match: {nodes: {robot: robot, person: person}}
    before: ["robot -is_with-> person"]
    after: ["robot -lost-> person", "person {visible: false}"]

  # --- reading and obeying "close your eyes" (the cognitive screening)
  - name: eyes_seen
    description: vision judged the patient's eyes open or closed (on the face it finds)
    on: eyes(closed=$closed)
    match: {nodes: {person: person}}
    after: ["person {eyes_closed: $closed}"]

  - name: eyes_closed_as_asked
    description: "the panel says \"close your eyes\", and the camera sees them closed: the answer"
    match:
      nodes: {person: {type: person, attrs: {eyes_closed: true}}, answer: {type: status, name: answer},
              test: test, part: {type: test_part, attrs: {observe: eyes}}}
      edges: ["test -is_in-> part"]
    before: ["person -waiting-> answer"]  # noqa: C401 (answers: voice, touch, tablet, camera)
    after: ["person -got-> answer {value: 'closed', by: 'camera'}"]  # noqa: C401

  - name: eyes_kept_open
    description: "ten seconds and the eyes did not close: the answer (no point)"
    match:
      nodes: {person: person, answer: {type: status, name: answer},
              test: test, part: {type: test_part, attrs: {observe: eyes}}}
      edges: ["test -is_in-> part"]
      where: "$person.eyes_closed != true"
    before: ["person -waiting-> answer"]  # noqa: C401 (answers: voice, touch, tablet, camera)
    for: 10s
    after: ["person -got-> answer {value: 'open', by: 'camera'}"]  # noqa: C401
