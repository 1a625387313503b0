# The rule tests of DESIGN.md, "Tools for rule authors", for the Speech agent.
grammar: ../speech.yaml
cases:
  - name: speaks a new sentence
    given: snapshots/question.yaml
    expect:
      fires: [start_speaking]
      actions: [{say: {text: "Do you need help to eat?"}}]
      during: ["robot -is-> speaking", "!robot -is_not-> speaking"]
      after:  ["robot -finish-> speaking"]
  - name: stays quiet with nothing to say
    given: snapshots/idle.yaml
    expect: {fires: []}
  - name: an answer arrives
    given: snapshots/waiting.yaml
    events: ["answer(value=2)"]
    expect:
      fires: [got_answer]
      after: ["person -got-> answer {value: 2}", "!person -waiting-> answer"]
  - name: silence
    given: snapshots/waiting.yaml
    advance: 8s
    expect: {fires: [no_answer], after: ["person -none-> answer"]}
  - name: not yet silence
    given: snapshots/waiting.yaml
    advance: 7s
    expect: {fires: [], after: ["person -waiting-> answer"]}
  - name: an answer before the timeout withdraws it
    given: snapshots/waiting.yaml
    events: ["answer(value=3)"]
    advance: 10s
    expect: {fires: [got_answer], not_fires: [no_answer]}
  - name: a failed utterance leaves the robot speaking-state as it was during
    given: snapshots/question.yaml
    fail: [say]
    expect:
      fires: [start_speaking]
      after: ["robot -is-> speaking", "!robot -finish-> speaking"]
