# The Tablet agent: the big-button answer device in the patient's hands.
agent: tablet
rules:
  - name: offer_options
    description: light up the options of the question being asked
    match:
      nodes: {tablet: {type: device, attrs: {kind: tablet}}, test: test,
              part: {type: test_part, attrs: {kind: question}}}
      edges: ["test -is_in-> part {options: $options}"]
      where: "len($options) > 0"
    before: ["!tablet -shows-> part"]
    action: offer(options=$options)
    after: ["tablet -shows-> part {options: $options}"]

  - name: options_changed
    match:
      nodes: {tablet: {type: device, attrs: {kind: tablet}}, test: test, part: test_part}
      edges: ["tablet -shows-> part {options: $shown}", "test -is_in-> part {options: $options}"]
      where: "$shown != $options"
    action: clear()
    after: ["!tablet -shows-> part"]

  - name: pressed_button
    description: a pressed button is the patient's answer
    on: touched(option=$option)
    match:
      nodes: {person: person, answer: {type: status, name: answer}}
    before: ["person -waiting-> answer"]  # noqa: C401 (answers: voice, touch, tablet)
    # Answers come by voice, touch or tablet: three agents write them, on purpose.
    after: ["person -got-> answer {value: $option, by: 'tablet'}"]  # noqa: C401
