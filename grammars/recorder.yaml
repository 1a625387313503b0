# The Recorder agent: films the session while a test runs.
agent: recorder
rules:
  - name: start_recording
    match:
      nodes: {robot: robot, recording: {type: status, name: recording},
              test: {type: test, attrs: {state: running}}}
    before: ["robot -is_not-> recording"]
    action: start_recording(test=$test)
    after: ["robot -is-> recording"]

  - name: stop_recording
    match:
      nodes: {robot: robot, recording: {type: status, name: recording},
              test: {type: test, attrs: {state: finished}}}
    before: ["robot -is-> recording"]
    action: stop_recording()
    after: ["robot -finish-> recording"]
