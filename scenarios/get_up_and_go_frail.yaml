# A frail patient: 75 s for the walk, and the camera loses them while they
# walk away (their back to it). The robot waits: no second "go", no call-back.
scenario: get-up-and-go-frail
protocol: get_up_and_go
patient: {id: P016, name: Dolores}
walk: 75s
events:
  - {at: 45s, leaves_view: 20s}
expect:
  status: done
  walk_s: 75.0
  band: "impaired mobility, risk of falls"
