# The CogniDrive agent: drives the robot to a place when the DSR asks it to
# (its perception keeps world -RT-> robot up to date while it moves).
agent: cognidrive
rules:
  - name: drive
    match: {nodes: {robot: robot, place: place, moving: {type: status, name: moving}}}
    before: ["robot -go_to-> place", "robot -is_not-> moving"]
    during: ["robot -go_to-> place", "robot -is-> moving"]
    action: drive(place=$place)
    after: ["robot -arrived-> place", "robot -is_not-> moving"]
    on_fail: ["robot -is_not-> moving"]
    on_cancel: ["robot -is_not-> moving"]
