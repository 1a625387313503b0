grammar: ../tablet.yaml
cases:
  - name: lights up the options
    given: snapshots/item.yaml
    expect:
      fires: [offer_options]
      actions: [{offer: {options: ["Unable", "Needs help cutting, spreading butter", "Independent"],
                         text: "Do you need help to eat?"}}]
      after: ["tablet -shows-> part"]
  - name: a pressed button answers
    given: snapshots/waiting.yaml
    events: ["touched(option=1)"]
    expect: {fires: [offer_options, pressed_button], after: ["person -got-> answer {value: 1, by: tablet}"]}
  - name: new options replace the old ones
    given: snapshots/next_question.yaml
    expect:
      fires: [options_changed, offer_options]
      actions: [clear, {offer: {options: ["Dependent", "Independent"], text: "Can you bathe alone?"}}]
  - name: a button pressed while the robot still reads the options answers
    given: snapshots/item.yaml
    events: ["touched(option=3)"]
    expect: {fires: [offer_options, pressed_while_asking], after: ["person -got-> answer {value: 3, by: tablet}"]}
  - name: a press while the robot waits is the waiting rule's, not the early one's
    given: snapshots/waiting.yaml
    events: ["touched(option=2)"]
    expect: {fires: [offer_options, pressed_button], not_fires: [pressed_while_asking]}
