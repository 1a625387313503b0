# CLARC is saying the question; the answer will be awaited when it finishes.
dsr: 1
nodes:
  world:    {type: world}
  robot:    {type: robot, attrs: {name: "CLARC", battery: 0.8, lang: "en"}}
  person:   {type: person, attrs: {name: "Carlos", id: "P001", visible: true, distance: 1.2}}
  speaking: {type: status, attrs: {kind: "speaking", since: 12.5}}
  answer:   {type: status, attrs: {kind: "answer"}}
  test:     {type: test, attrs: {protocol: "barthel", lang: "en", state: "running", current: "feeding"}}
  part:     {type: test_part, attrs: {item: "feeding", kind: "question", spoken: "Do you need help to eat?"}}
edges:
  - world -RT-> robot   {translation: [0, 0, 0], rotation: [0, 0, 0]}
  - world -RT-> person  {translation: [1.2, 0, 0], rotation: [0, 0, 3.1416]}
  - robot -is_with-> person
  - robot -is-> speaking
  - person -performs-> test
  - test -is_in-> part  {text: "Do you need help to eat?", item: "feeding", kind: "question"}
