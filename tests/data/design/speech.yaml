# DESIGN.md's example grammar, verbatim: the contract the tests hold it to.
agent: speech
rules:
  - name: start_speaking
    match:                                   # context: holds in all three states
      nodes: {robot: robot, speaking: status, test: test, part: test_part}
      edges: ["test -is_in-> part {text: $text}"]
      where: "$text != ''"
    before: ["robot -is_not-> speaking"]
    during: ["robot -is-> speaking"]         # published before the action starts
    action: say(text=$text)
    after:  ["robot -finish-> speaking"]     # published when the action ends

  - name: got_answer
    on: answer(value=$value)                 # a HAL event, not a DSR change
    match: {nodes: {person: person, answer: status}}
    before: ["person -waiting-> answer"]
    after:  ["person -got-> answer {value: $value}"]

  - name: no_answer
    match: {nodes: {person: person, answer: status}}
    before: ["person -waiting-> answer"]
    for: 8s                                  # the match must hold this long
    after:  ["person -none-> answer"]
