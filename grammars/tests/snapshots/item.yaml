# PELEA has written the feeding question; CLARC is with the patient and not speaking.
dsr: 1
nodes:
  world:     {type: world}
  robot:     {type: robot, attrs: {name: "CLARC"}}
  person:    {type: person, attrs: {name: "Carlos", id: "P001", visible: true}}
  speaking:  {type: status}
  answer:    {type: status}
  help:      {type: status}
  recording: {type: status}
  moving:    {type: status}
  panel:     {type: device, attrs: {kind: "panel"}}
  tablet:    {type: device, attrs: {kind: "tablet"}}
  test:      {type: test, attrs: {protocol: "barthel", state: "running"}}
  part:      {type: test_part, attrs: {item: "feeding", kind: "question"}}
  feeding:  {type: item, attrs: {id: "feeding", text: "Do you need help to eat?", status: "asking"}}
  room1:     {type: place, attrs: {name: "Room 1"}}
edges:
  - world -RT-> robot  {translation: [0, 0, 0], rotation: [0, 0, 0]}
  - world -RT-> person {translation: [1.2, 0, 0], rotation: [0, 0, 3.1416]}
  - world -RT-> room1  {translation: [3.0, 1.0, 0], rotation: [0, 0, 1.5708]}
  - robot -is_with-> person
  - robot -is_not-> speaking
  - robot -is_not-> recording
  - robot -is_not-> moving
  - robot -uses-> panel
  - robot -uses-> tablet
  - test -is_in-> part {text: "Do you need help to eat?", item: "feeding", kind: "question", options: ["Unable", "Needs help cutting, spreading butter", "Independent"]}
  - test -current-> feeding
