# The timed Get Up & Go: the patient stands up, walks three metres, turns,
# walks back and sits down in 14 s, followed by the (simulated) body tracker.
scenario: get-up-and-go
protocol: get_up_and_go
patient: {id: P014, name: Mercedes}
walk: 14s
expect:
  status: done
  total: 14.0
  walk_s: 14.0
  band: "risk of falls"  # 13.5 s or more (Shumway-Cook 2000)
