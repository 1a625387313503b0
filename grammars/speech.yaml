# The Speech agent: says what the test part asks, then waits for the answer.
# Its first three rules are DESIGN.md's; the others close the loop (a new
# sentence makes the robot ready to speak again; a question said is an answer
# awaited; a sentence changed mid-way is said anew).
agent: speech
rules:
  - name: start_speaking
    description: say the sentence PELEA wrote into the test part
    match:
      nodes: {robot: robot, speaking: {type: status, name: speaking}, test: test, part: test_part}
      edges: ["test -is_in-> part {text: $text}"]
      where: "$text != ''"
    before: ["robot -is_not-> speaking"]
    during: ["robot -is-> speaking"]         # published before the action starts
    action: say(text=$text)
    after:  ["robot -finish-> speaking", "part {spoken: $text}"]
    on_cancel: ["robot -is_not-> speaking"]  # the sentence changed: ready to say the new one
    on_fail: ["robot -finish-> speaking", "part {failed: $text}"]  # PELEA decides what next

  - name: new_sentence
    description: a sentence not yet said makes the robot ready to speak again
    match:
      nodes: {robot: robot, speaking: {type: status, name: speaking}, test: test, part: test_part}
      edges: ["test -is_in-> part {text: $text}"]
      where: "$text != '' and $text != $part.spoken and $text != $part.failed"
    before: ["robot -finish-> speaking"]
    after:  ["robot -is_not-> speaking"]

  - name: await_answer
    description: once a question has been said, wait for the patient's answer
    match:
      nodes:
        robot: robot
        speaking: {type: status, name: speaking}
        person: person
        answer: {type: status, name: answer}
        test: test
        part: {type: test_part, attrs: {kind: question}}
      edges: ["test -is_in-> part {text: $text}", "robot -finish-> speaking"]
      where: "$text == $part.spoken"
      not: ["person -waiting-> answer", "person -got-> answer", "person -none-> answer"]
    before: ["robot -is_with-> person"]
    after: ["robot -is_with-> person", "person -waiting-> answer"]  # noqa: C401 (answers: voice, touch, tablet)

  - name: listen
    description: while the robot waits for an answer, the recogniser listens with the question's grammar
    match:
      nodes: {person: person, answer: {type: status, name: answer}, test: test,
              part: {type: test_part, attrs: {kind: question}}}
      edges: ["test -is_in-> part {options: $options}"]
      where: "$part.open != true and not $part.observe"   # an observed item is watched, not heard
    before: ["person -waiting-> answer"]
    action: listen(options=$options)     # its answer comes back as an event

  - name: listen_open
    description: an open question (nothing read out to choose from); the recogniser hears the words said
    match:
      nodes: {person: person, answer: {type: status, name: answer}, test: test,
              part: {type: test_part, attrs: {kind: question, open: true}}}
      edges: ["test -is_in-> part {hears: $hears}"]
    before: ["person -waiting-> answer"]
    action: listen(hears=$hears)         # its answer: the phrases heard, in order

  - name: got_answer
    description: the recogniser heard one of the options
    on: answer(value=$value)                 # a HAL event, not a DSR change
    match: {nodes: {person: person, answer: {type: status, name: answer}}}
    before: ["person -waiting-> answer"]  # noqa: C401 (answers: voice, touch, tablet)
    after:  ["person -got-> answer {value: $value, by: 'voice'}"]  # noqa: C401 (answers: voice, touch, tablet)

  - name: misheard
    description: the recogniser heard words that are none of the options; the wait goes on
    on: unrecognised(text=$heard)
    match: {nodes: {person: person, answer: {type: status, name: answer}}}
    before: ["person -waiting-> answer"]  # noqa: C401 (answers: voice, touch, tablet)
    after: ["person -waiting-> answer", "answer {text: $heard}"]  # noqa: C401 (answers: voice, touch, tablet)

  - name: no_answer
    description: eight seconds of silence (an item the robot watches has its own wait)
    match:
      nodes: {person: person, answer: {type: status, name: answer}, test: test, part: test_part}
      edges: ["test -is_in-> part"]
      where: "not $part.observe"
    before: ["person -waiting-> answer"]  # noqa: C401 (answers: voice, touch, tablet)
    for: 8s                                  # the match must hold this long
    after:  ["person -none-> answer"]  # noqa: C401 (PELEA also writes it for an answer that is no option)

  - name: asks_for_help
    description: the patient said "help" or asked for a repeat instead of answering
    on: command(name=$what)
    match:
      nodes: {person: person, answer: {type: status, name: answer}, help: {type: status, name: help}}
    before: ["person -waiting-> answer"]
    after: ["person -waiting-> answer", "person -wants-> help {what: $what}"]

