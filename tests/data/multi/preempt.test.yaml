grammars: [speech.yaml, safety.yaml, body.yaml]
cases:
  - name: a fall cuts the sentence off
    given: snapshots/question.yaml
    running: [speech.start_speaking]
    events: ["phase(name=fallen)"]
    expect:
      fires: [speech.start_speaking, body.posture, safety.patient_fell]
      cancelled: [{speech.start_speaking: {text: "Do you need help to eat?"}}]
      actions: [{speech.say: {text: "Do you need help to eat?"}}, {safety.call_clinician: {reason: the patient has fallen}}]
      after: ["robot -is_not-> speaking", "!robot -is-> speaking", "test {paused: true}"]
