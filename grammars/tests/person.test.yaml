grammar: ../person.yaml
cases:
  - name: the patient leaves the field of view
    given: snapshots/item.yaml
    events: ["person_lost()"]
    expect:
      fires: [person_left]
      after: ["robot -lost-> person", "!robot -is_with-> person", "person {visible: false}"]
  - name: and comes back
    given: snapshots/item.yaml
    events: ["person_lost()", "person_seen(distance=1.4)"]
    expect:
      fires: [person_left, person_found]
      after: ["robot -is_with-> person", "person {visible: true, distance: 1.4}"]
  - name: the patient the robot looks for is spotted
    given:
      dsr: 1
      nodes: {robot: {type: robot}, person: {type: person}}
      edges: ["robot -searching-> person"]
    events: ["person_seen(distance=2.5)"]
    expect: {fires: [person_spotted], after: ["robot -is_with-> person", "person {distance: 2.5}"]}
  - name: seeing someone already there changes nothing
    given: snapshots/item.yaml
    events: ["person_seen(distance=1.2)"]
    expect: {fires: []}
