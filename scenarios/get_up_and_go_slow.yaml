# A slow walk, timed phase by phase: 32 s in all, a risk of falls.
scenario: get-up-and-go-slow
protocol: get_up_and_go
lang: es
patient: {id: P015, name: Ramon}
walk: {sitting: 1s, standing_up: 5s, walking_away: 10s, turning: 4s, walking_back: 8s, sitting_down: 4s}
expect:
  status: done
  walk_s: 32.0
  band: "movilidad alterada, riesgo de caídas"
