grammar: ../absence_watch.yaml
cases:
  - name: calls the clinician when the patient is out of view
    given:
      dsr: 1
      nodes:
        robot:  {type: robot}
        person: {type: person}
      edges: ["robot -lost-> person"]
    expect:
      fires: [patient_out_of_view]
      actions: [{call_clinician: {reason: "the patient is out of view"}}]
      after: ["robot -lost-> person"]
  - name: stays quiet while the patient is in view
    given:
      dsr: 1
      nodes:
        robot:  {type: robot}
        person: {type: person}
      edges: ["robot -is_with-> person"]
    expect: {not_fires: [patient_out_of_view]}
  - name: notes a skipped item, not an answered one
    given:
      dsr: 1
      nodes:
        feeding: {type: item, attrs: {id: feeding, status: skipped}}
        bathing: {type: item, attrs: {id: bathing, status: answered}}
    expect:
      fires: [item_skipped]
      actions: [{note: {text: "skipped feeding"}}]
