grammar: ../recorder.yaml
cases:
  - name: films while the test runs
    given: snapshots/item.yaml
    expect: {fires: [start_recording], actions: [{start_recording: {test: test}}], after: ["robot -is-> recording"]}
  - name: stops when it is over
    given: snapshots/finished.yaml
    expect: {fires: [stop_recording], after: ["robot -finish-> recording"]}
