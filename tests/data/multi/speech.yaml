# Speech, as in DESIGN.md, with an on_cancel: a sentence cut off leaves the robot ready to speak.
agent: speech
rules:
  - name: start_speaking
    match:
      nodes: {robot: robot, speaking: status, test: test, part: test_part}
      edges: ["test -is_in-> part {text: $text}"]
      where: "$text != ''"
    before: ["robot -is_not-> speaking"]
    during: ["robot -is-> speaking"]
    action: say(text=$text)
    after: ["robot -finish-> speaking"]
    on_cancel: ["robot -is_not-> speaking"]

  - name: greet
    description: a rule name the safety agent has too (a bare 'greet' is ambiguous)
    on: hello()
    match: {nodes: {robot: robot}}
    action: say(text='Hello')
