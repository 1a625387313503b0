grammar: ../tablet.yaml
cases:
  - name: lights up the options
    given: snapshots/item.yaml
    expect:
      fires: [offer_options]
      actions: [{offer: {options: ["Unable", "Needs help cutting, spreading butter", "Independent"]}}]
      after: ["tablet -shows-> part"]
  - name: a pressed button answers
    given: snapshots/waiting.yaml
    events: ["touched(option=1)"]
    expect: {fires: [offer_options, pressed_button], after: ["person -got-> answer {value: 1, by: tablet}"]}
  - name: new options replace the old ones
    given: snapshots/next_question.yaml
    expect:
      fires: [options_changed, offer_options]
      actions: [clear, {offer: {options: ["Dependent", "Independent"]}}]
