# Several agents in one rule test: the project's declared agents, each with its own
# engine over one DSR and one virtual clock, as in a session. `running:` keeps an
# action going (a long sentence), so that another agent's change can cut it off.
agents: [speech, pelea, hmc, safety]
cases:
  - name: the patient walks away mid-sentence; PELEA's call-back cuts the question off
    given: snapshots/question_to_say.yaml
    running: [speech.start_speaking]            # the question is being said
    events: ["plan(action='call_back', item='')"]
    expect:
      fires: [speech.start_speaking, pelea.call_back, speech.start_speaking]
      cancelled: [{speech.start_speaking: {text: "Do you need help to eat?"}}]
      actions:
        - {speech.say: {text: "Do you need help to eat?"}}
        - {speech.say: {text: "Carlos, please come back in front of me."}}
      after:
        - "robot -is-> speaking"                # saying the call-back now
        - "test -is_in-> part {text: 'Carlos, please come back in front of me.', kind: call_back}"

  - name: a fall while the robot speaks calls the clinician and pauses the test
    given: snapshots/question_to_say.yaml
    running: [speech.start_speaking]
    events: ["phase(name=fallen)"]              # the body tracker, through the HMC agent
    expect:
      fires: [speech.start_speaking, hmc.body_phase, safety.patient_fell]
      # Safety pauses the test (PELEA asks nothing more); the sentence in hand goes on.
      cancelled: []
      actions:
        - {speech.say: {text: "Do you need help to eat?"}}
        - {safety.call_clinician: {reason: "the patient has fallen"}}
      after:
        - "test {paused: true, paused_because: 'the patient has fallen'}"
        - "robot -calls-> clinician {reason: 'the patient has fallen'}"
        - "robot -is-> speaking"
