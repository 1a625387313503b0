# The Get Up & Go test: the robot has said the instructions.
dsr: 1
nodes:
  world: {type: world}
  room1: {type: room, attrs: {name: "Room 1"}}
  robot: {type: robot, attrs: {name: "CLARC", lang: "en", state: "ready"}}
  person: {type: person, attrs: {name: "Mercedes", id: "P014", role: "patient", visible: true, distance: 1.2}}
  clinician: {type: clinician, attrs: {name: "the clinician", id: "C001"}}
  speaking: {type: status, attrs: {kind: "speaking"}}
  answer: {type: status, attrs: {kind: "answer"}}
  help: {type: status, attrs: {kind: "help"}}
  recording: {type: status, attrs: {kind: "recording"}}
  moving: {type: status, attrs: {kind: "moving"}}
  panel: {type: device, attrs: {kind: "panel", state: "ready"}}
  tablet: {type: device, attrs: {kind: "tablet", state: "ready"}}
  camera: {type: device, attrs: {kind: "camera", state: "ready"}}
  base: {type: device, attrs: {kind: "base", state: "ready"}}
  test: {type: test, attrs: {protocol: "get_up_and_go", lang: "en", state: "running", greeted: true, introduced: true, goodbye: false, stored: false, notified: false, kind: "timed", max_total: 0, instructed: false, walking: false, walked: false, greeting: "Hello Mercedes, I am the assistant robot. Nice to meet you.", intro: "Now we are going to do a short walking test. I will time how long it takes.", call_back: "Mercedes, please come back in front of me.", goodbye_text: "Thank you, Mercedes. We have finished. Goodbye!", notify_text: "Mercedes has done the Timed Get Up and Go test in {total} seconds.", instructions: "Please sit on the chair, with your back against it and your arms resting. When I say go, stand up, walk to the line on the floor, three metres away, turn around, walk back to the chair and sit down again. Walk at your usual pace, safely. If you normally use a walking stick, you can use it.", start_text: "Ready? Go!"}}
  part: {type: test_part, attrs: {text: "", kind: "instruct", spoken: "Please sit on the chair, with your back against it and your arms resting. When I say go, stand up, walk to the line on the floor, three metres away, turn around, walk back to the chair and sit down again. Walk at your usual pace, safely. If you normally use a walking stick, you can use it.", failed: ""}}
edges:
  - 'world -RT-> room1 {translation: [0.0, 0.0, 0.0], rotation: [0.0, 0.0, 0.0]}'
  - 'room1 -RT-> robot {translation: [1.0, 1.0, 0.0], rotation: [0.0, 0.0, 0.0]}'
  - 'world -RT-> person {translation: [2.2, 1.0, 0.0], rotation: [0.0, 0.0, 3.1416]}'
  - robot -in-> room1
  - person -in-> room1
  - clinician -in-> room1
  - robot -is_not-> recording
  - robot -is_not-> moving
  - robot -uses-> panel
  - robot -uses-> tablet
  - robot -uses-> camera
  - robot -uses-> base
  - robot -is_with-> person
  - 'test -is_in-> part {text: "Please sit on the chair, with your back against it and your arms resting. When I say go, stand up, walk to the line on the floor, three metres away, turn around, walk back to the chair and sit down again. Walk at your usual pace, safely. If you normally use a walking stick, you can use it.", kind: "instruct", item: "", options: []}'
  - person -performs-> test
  - clinician -supervises-> test
  - robot -finish-> speaking
