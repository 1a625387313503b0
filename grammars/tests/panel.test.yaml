grammar: ../panel.yaml
cases:
  - name: shows the question and its options
    given: snapshots/item.yaml
    expect:
      fires: [show_question]
      actions: [{show: {text: "Do you need help to eat?",
                        options: ["Unable", "Needs help cutting, spreading butter", "Independent"],
                        shows: null, pictures: null}}]   # (an item the robot watches sets them)
      after: ["panel -shows-> part {text: 'Do you need help to eat?'}"]
  - name: a touch answers
    given: snapshots/waiting.yaml
    events: ["touched(option=2)"]
    expect:
      fires: [touched_option]
      after: ["person -got-> answer {value: 2, by: touch}"]
  - name: a touch while nobody waits does nothing
    given: snapshots/item.yaml
    events: ["touched(option=2)"]
    expect: {not_fires: [touched_option]}
  - name: the next question replaces the old one
    given: snapshots/next_question.yaml
    expect:
      fires: [question_changed, show_question]
      actions: [clear, {show: {text: "Can you bathe alone?", options: ["Dependent", "Independent"],
                               shows: null, pictures: null}}]
      after: ["panel -shows-> part {text: 'Can you bathe alone?'}"]
