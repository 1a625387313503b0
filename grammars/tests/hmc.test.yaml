grammar: ../hmc.yaml
cases:
  - name: the patient stands up and walks
    given: snapshots/item.yaml
    events: ["phase(name=standing_up)", "phase(name=walking_away)"]
    expect: {fires: [body_phase, body_phase], after: ["person {posture: walking_away}"]}
