# A Barthel test with 8 of its 10 items answered: what PELEA plans from.
dsr: 1
nodes:
  world: {type: world}
  robot: {type: robot}
  person: {type: person}
  answer: {type: status}
  clinician: {type: clinician}
  test: {type: test, attrs: {protocol: "barthel", greeted: true, introduced: true}}
  feeding: {type: item, attrs: {id: "feeding", order: 1, status: "answered", tries: 1}}
  bathing: {type: item, attrs: {id: "bathing", order: 2, status: "answered", tries: 1}}
  grooming: {type: item, attrs: {id: "grooming", order: 3, status: "answered", tries: 1}}
  dressing: {type: item, attrs: {id: "dressing", order: 4, status: "answered", tries: 1}}
  bowels: {type: item, attrs: {id: "bowels", order: 5, status: "answered", tries: 1}}
  bladder: {type: item, attrs: {id: "bladder", order: 6, status: "answered", tries: 1}}
  toilet_use: {type: item, attrs: {id: "toilet_use", order: 7, status: "answered", tries: 1}}
  transfers: {type: item, attrs: {id: "transfers", order: 8, status: "answered", tries: 1}}
  mobility: {type: item, attrs: {id: "mobility", order: 9, status: "pending", tries: 0}}
  stairs: {type: item, attrs: {id: "stairs", order: 10, status: "pending", tries: 0}}
edges:
  - robot -is_with-> person
  - test -has-> feeding
  - test -has-> bathing
  - test -has-> grooming
  - test -has-> dressing
  - test -has-> bowels
  - test -has-> bladder
  - test -has-> toilet_use
  - test -has-> transfers
  - test -has-> mobility
  - test -has-> stairs
