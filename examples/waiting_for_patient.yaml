# CLARC waits in Room 1 for the patient; the clinician has started the session.
dsr: 1
nodes:
  world:     {type: world}
  room1:     {type: room, attrs: {name: "Room 1"}}
  robot:     {type: robot, attrs: {name: "CLARC", battery: 0.92, lang: "en"}}
  camera:    {type: device, attrs: {kind: "camera", state: "on"}}
  panel:     {type: device, attrs: {kind: "panel", state: "idle"}}
  clinician: {type: clinician, attrs: {name: "Dr. Ruiz", id: "C01"}}
  person:    {type: person, attrs: {name: "Carlos", id: "P001", visible: false}}
  speaking:  {type: status, attrs: {kind: "speaking"}}
  test:      {type: test, attrs: {protocol: "barthel", lang: "en", state: "waiting"}}
edges:
  - world -RT-> room1      {translation: [0, 0, 0], rotation: [0, 0, 0]}
  - room1 -RT-> robot      {translation: [2.0, 1.5, 0], rotation: [0, 0, 1.5708]}
  - robot -RT-> camera     {translation: [0.1, 0, 1.2], rotation: [0, 0.2, 0]}
  - robot -RT-> panel      {translation: [0.15, 0, 1.0], rotation: [0, 0, 0]}
  - robot -in-> room1
  - robot -uses-> camera
  - robot -uses-> panel
  - clinician -supervises-> test
  - robot -searching-> person
  - robot -is_not-> speaking
