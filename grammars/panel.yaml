# The Panel agent: the robot's chest touchscreen shows the question and its
# options, and a touch on an option answers it.
agent: panel
rules:
  - name: show_question
    description: show the part of the test the robot is at
    match:
      nodes: {panel: {type: device, attrs: {kind: panel}}, test: test,
              part: {type: test_part, attrs: {kind: question}}}
      edges: ["test -is_in-> part {text: $text, options: $options}"]
      where: "$text != ''"
    before: ["!panel -shows-> part"]
    # an observed item may show its own text ("CLOSE YOUR EYES"); naming and copying, pictures
    action: show(text=$text, options=$options, shows=$part.shows, pictures=$part.pictures)
    after: ["panel -shows-> part {text: $text, options: $options, pictures: $part.pictures}"]

  - name: question_changed
    description: "the test moved on: clear the screen for the next part"
    match:
      nodes: {panel: {type: device, attrs: {kind: panel}}, test: test, part: test_part}
      edges: ["panel -shows-> part {text: $shown}", "test -is_in-> part {text: $text}"]
      where: "$shown != $text"
    action: clear()
    after: ["!panel -shows-> part"]

  - name: touched_option
    description: a touch on an option is the patient's answer
    on: touched(option=$option)
    match:
      nodes: {person: person, answer: {type: status, name: answer}}
    # Answers come by voice, touch or tablet: three agents write them, on purpose.
    before: ["person -waiting-> answer"]  # noqa: C401
    after: ["person -got-> answer {value: $option, by: 'touch'}"]  # noqa: C401
