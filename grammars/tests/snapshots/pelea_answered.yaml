# The patient touched option 2 of the feeding item (score 5).
dsr: 1
nodes:
  world: {type: world}
  room1: {type: room, attrs: {name: "Room 1"}}
  robot: {type: robot, attrs: {name: "CLARC", lang: "en", state: "ready"}}
  person: {type: person, attrs: {name: "Carlos", id: "P001", role: "patient", visible: true, distance: 1.2}}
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
  test: {type: test, attrs: {protocol: "barthel", lang: "en", state: "running", greeted: true, introduced: true, goodbye: false, stored: false, notified: false, max_total: 15, greeting: "Hello Carlos, I am the assistant robot. Nice to meet you.", intro: "I am going to ask you some questions about your daily activities. For each question I will read some answers. You can say the number of your answer, or touch it on the screen.", call_back: "Carlos, please come back in front of me.", goodbye_text: "Thank you, Carlos. We have finished. Goodbye!", notify_text: "Carlos has finished the Barthel index: {total} of {max_total} points."}}
  part: {type: test_part, attrs: {text: "", kind: "question", spoken: "Do you need help to eat? The answers are: one: I cannot eat on my own, two: I need help to cut food or spread butter, or soft food, three: I eat on my own.", failed: "", item: "feeding"}}
  feeding: {type: item, attrs: {id: "feeding", order: 1, text: "Do you need help to eat?", prompt: "Do you need help to eat? The answers are: one: I cannot eat on my own, two: I need help to cut food or spread butter, or soft food, three: I eat on my own.", repeat: "The answers are: one: I cannot eat on my own, two: I need help to cut food or spread butter, or soft food, three: I eat on my own.", describe: "Let me explain. Do you need help to eat? Choose the answer closest to what you do on a normal day. The answers are: one: I cannot eat on my own, two: I need help to cut food or spread butter, or soft food, three: I eat on my own. Say the number, or touch the answer on the screen.", options: ["I cannot eat on my own", "I need help to cut food or spread butter, or soft food", "I eat on my own"], status: "asking", tries: 1, max_score: 10}}
  feeding_1: {type: option, attrs: {index: 1, text: "I cannot eat on my own", score: 0}}
  feeding_2: {type: option, attrs: {index: 2, text: "I need help to cut food or spread butter, or soft food", score: 5}}
  feeding_3: {type: option, attrs: {index: 3, text: "I eat on my own", score: 10}}
  bathing: {type: item, attrs: {id: "bathing", order: 2, text: "Can you take a bath or a shower on your own?", prompt: "Can you take a bath or a shower on your own? The answers are: one: I need help to bathe, two: I bathe or shower alone.", repeat: "The answers are: one: I need help to bathe, two: I bathe or shower alone.", describe: "Let me explain. Can you take a bath or a shower on your own? Choose the answer closest to what you do on a normal day. The answers are: one: I need help to bathe, two: I bathe or shower alone. Say the number, or touch the answer on the screen.", options: ["I need help to bathe", "I bathe or shower alone"], status: "pending", tries: 0, max_score: 5}}
  bathing_1: {type: option, attrs: {index: 1, text: "I need help to bathe", score: 0}}
  bathing_2: {type: option, attrs: {index: 2, text: "I bathe or shower alone", score: 5}}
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
  - 'test -is_in-> part {text: "Do you need help to eat? The answers are: one: I cannot eat on my own, two: I need help to cut food or spread butter, or soft food, three: I eat on my own.", kind: "question", item: "feeding", options: ["I cannot eat on my own", "I need help to cut food or spread butter, or soft food", "I eat on my own"]}'
  - person -performs-> test
  - clinician -supervises-> test
  - test -has-> feeding
  - feeding -has-> feeding_1
  - feeding -has-> feeding_2
  - feeding -has-> feeding_3
  - test -has-> bathing
  - bathing -has-> bathing_1
  - bathing -has-> bathing_2
  - robot -finish-> speaking
  - test -current-> feeding
  - 'person -got-> answer {value: 2, by: "touch"}'
