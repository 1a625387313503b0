# The patient sits in front of CLARC; PELEA has written the feeding question.
dsr: 1
nodes:
  world:    {type: world}
  robot:    {type: robot, attrs: {name: "CLARC", battery: 0.8, lang: "en"}}
  person:   {type: person, attrs: {name: "Carlos", id: "P001", visible: true, distance: 1.2}}
  speaking: {type: status, attrs: {kind: "speaking"}}
  answer:   {type: status, attrs: {kind: "answer"}}
  test:     {type: test, attrs: {protocol: "barthel", lang: "en", state: "running", current: "feeding"}}
  part:     {type: test_part, attrs: {item: "feeding", kind: "question"}}
  feeding:  {type: item, attrs: {id: "feeding", order: 1, status: "asking", tries: 0}}
  feeding_1: {type: option, attrs: {index: 1, score: 0, text: "Unable"}}
  feeding_2: {type: option, attrs: {index: 2, score: 5, text: "Needs help cutting, spreading butter, etc."}}
  feeding_3: {type: option, attrs: {index: 3, score: 10, text: "Independent"}}
edges:
  - world -RT-> robot   {translation: [0, 0, 0], rotation: [0, 0, 0]}
  - world -RT-> person  {translation: [1.2, 0, 0], rotation: [0, 0, 3.1416]}
  - robot -is_with-> person
  - robot -is_not-> speaking
  - person -performs-> test
  - test -has-> feeding
  - test -current-> feeding
  - feeding -has-> feeding_1
  - feeding -has-> feeding_2
  - feeding -has-> feeding_3
  - test -is_in-> part  {text: "Do you need help to eat?", item: "feeding", kind: "question"}
