# The Tablet agent: the big-button answer device in the patient's hands.
agent: tablet
rules:
  - name: offer_options
    description: light up the options of the question being asked, under the question
    match:
      nodes: {tablet: {type: device, attrs: {kind: tablet}}, test: test, item: item,
              part: {type: test_part, attrs: {kind: question}}}
      edges: ["test -is_in-> part {options: $options}", "test -current-> item"]
      where: "len($options) > 0"
    before: ["!tablet -shows-> part"]
    action: offer(options=$options, text=$item.text)
    after: ["tablet -shows-> part {options: $options}"]

  - name: options_changed
    match:
      nodes: {tablet: {type: device, attrs: {kind: tablet}}, test: test, part: test_part}
      edges: ["tablet -shows-> part {options: $shown}", "test -is_in-> part {options: $options}"]
      where: "$shown != $options"
    action: clear()
    after: ["!tablet -shows-> part"]

  - name: offer_canvas
    description: "an item drawn on the tablet (writing, copying): a blank page and a Done button"
    match:
      nodes: {tablet: {type: device, attrs: {kind: tablet}}, test: test,
              part: {type: test_part, attrs: {kind: question}}}
      edges: ["test -is_in-> part {text: $text}"]
      where: "$part.observe == 'writing' or $part.observe == 'copying'"
    before: ["!tablet -shows-> part"]
    action: canvas(text=$text)
    after: ["tablet -shows-> part {options: [], canvas: true}"]

  - name: canvas_done
    description: "the drawing item is over: take the page away"
    match:
      nodes: {tablet: {type: device, attrs: {kind: tablet}}, test: test, part: test_part}
      edges: ["tablet -shows-> part {canvas: true}", "test -is_in-> part"]
      where: "$part.observe != 'writing' and $part.observe != 'copying'"
    action: clear()
    after: ["!tablet -shows-> part"]

  - name: drawn
    description: "the patient drew and touched Done: the strokes are the answer"
    on: drawn(strokes=$strokes)
    match:
      nodes: {person: person, answer: {type: status, name: answer}}
    before: ["person -waiting-> answer"]  # noqa: C401 (answers: voice, touch, tablet)
    after: ["person -got-> answer {value: $strokes, by: 'tablet'}"]  # noqa: C401

  - name: drawing_abandoned
    description: "no drawing after ninety seconds: the page is taken as it is (blank)"
    match:
      nodes: {person: person, answer: {type: status, name: answer}, test: test, part: test_part}
      edges: ["test -is_in-> part"]
      where: "$part.observe == 'writing' or $part.observe == 'copying'"
    before: ["person -waiting-> answer"]  # noqa: C401 (answers: voice, touch, tablet)
    for: 90s   # within PELEA's 120 s for asking (clarc.pelea.executive.TIMEOUTS)
    after: ["person -got-> answer {value: [], by: 'tablet'}"]  # noqa: C401

  - name: pressed_while_asking
    description: a button pressed while the robot still reads the question or its options is the answer
    on: touched(option=$option)
    match:
      nodes: {person: person, answer: {type: status, name: answer}, test: test,
              part: {type: test_part, attrs: {kind: question}}}
      edges: ["test -is_in-> part"]
      not: ["person -waiting-> answer", "person -got-> answer", "person -none-> answer"]  # noqa: C401
    after: ["person -got-> answer {value: $option, by: 'tablet'}"]  # noqa: C401

  - name: pressed_button
    description: a pressed button is the patient's answer
    on: touched(option=$option)
    match:
      nodes: {person: person, answer: {type: status, name: answer}}
    before: ["person -waiting-> answer"]  # noqa: C401 (answers: voice, touch, tablet)
    # Answers come by voice, touch or tablet: three agents write them, on purpose.
    after: ["person -got-> answer {value: $option, by: 'tablet'}"]  # noqa: C401
