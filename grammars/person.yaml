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
