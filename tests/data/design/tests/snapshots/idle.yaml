# Nothing to say: the sentence is empty.
dsr: 1
nodes:
  world:    {type: world}
  robot:    {type: robot}
  person:   {type: person}
  speaking: {type: status}
  answer:   {type: status}
  test:     {type: test, attrs: {protocol: barthel}}
  part:     {type: test_part}
edges:
  - world -RT-> robot   {translation: [0, 0, 0], rotation: [0, 0, 0]}
  - world -RT-> person  {translation: [1.2, 0, 0], rotation: [0, 0, 3.1416]}
  - robot -is_with-> person
  - robot -is_not-> speaking
  - test -is_in-> part  {text: ""}
