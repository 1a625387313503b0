# PELEA has written the feeding question; CLARC is with the patient (sitting) and not
# speaking yet; the clinician supervises from the room.
dsr: 1
nodes:
  world:     {type: world}
  robot:     {type: robot, attrs: {name: "CLARC"}}
  person:    {type: person, attrs: {name: "Carlos", id: "P001", visible: true, posture: "sitting"}}
  clinician: {type: clinician, attrs: {name: "the clinician", id: "C001"}}
  speaking:  {type: status}
  answer:    {type: status}
  help:      {type: status}
  test:      {type: test, attrs: {protocol: "barthel", state: "running", call_back: "Carlos, please come back in front of me."}}
  part:      {type: test_part, attrs: {item: "feeding", kind: "question", spoken: "", failed: ""}}
  feeding:   {type: item, attrs: {id: "feeding", text: "Do you need help to eat?", status: "asking"}}
edges:
  - world -RT-> robot  {translation: [0, 0, 0], rotation: [0, 0, 0]}
  - world -RT-> person {translation: [1.2, 0, 0], rotation: [0, 0, 3.1416]}
  - robot -is_with-> person
  - robot -is_not-> speaking
  - clinician -supervises-> test
  - test -is_in-> part {text: "Do you need help to eat?", item: "feeding", kind: "question", options: ["Unable", "Needs help cutting, spreading butter", "Independent"]}
  - test -current-> feeding
