grammar: ../cognidrive.yaml
cases:
  - name: drives to the place it is asked to
    given: snapshots/go_to_room.yaml
    expect:
      fires: [drive]
      actions: [{drive: {place: room1}}]
      during: ["robot -is-> moving", "robot -go_to-> room1"]
      after: ["robot -arrived-> room1", "!robot -go_to-> room1", "robot -is_not-> moving"]
  - name: a failed drive drops the goal (PELEA sees it and replans)
    given: snapshots/go_to_room.yaml
    fail: [drive]
    expect: {fires: [drive], after: ["!robot -go_to-> room1", "!robot -arrived-> room1",
                                     "robot -is_not-> moving"]}
