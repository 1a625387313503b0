# A question to say; the patient sits in front of the robot, a clinician is in the room.
dsr: 1
nodes:
  world:     {type: world}
  robot:     {type: robot}
  person:    {type: person, attrs: {posture: sitting}}
  clinician: {type: clinician}
  speaking:  {type: status}
  test:      {type: test, attrs: {protocol: barthel}}
  part:      {type: test_part}
edges:
  - world -RT-> robot   {translation: [0, 0, 0], rotation: [0, 0, 0]}
  - world -RT-> person  {translation: [1.2, 0, 0], rotation: [0, 0, 3.1416]}
  - robot -is_with-> person
  - robot -is_not-> speaking
  - test -is_in-> part  {text: "Do you need help to eat?"}
