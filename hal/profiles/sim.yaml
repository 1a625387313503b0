# Everything simulated, so a session runs anywhere, deterministically and in
# virtual time. Only the voice is real: espeak-ng when it is installed, the
# silent backend (durations estimated from the text) when it is not.
profile: sim
description: simulated robot and patient; espeak-ng voice when available
roles:
  tts:      {backend: espeak, options: {}, fallback: silent}
  asr:      {backend: scripted}          # the scenario's answers
  camera:   {backend: synthetic, options: {noise: 0, width: 320, height: 240}}  # drawn frames; a still scene is drawn once
  recorder: {backend: opencv}
  vision:   {backend: haar}
  panel:    {backend: sim, options: {latency: 0.05}}
  tablet:   {backend: sim, options: {latency: 0.12}}
  base:     {backend: sim, options: {max_speed: 0.4, max_turn_rate: 1.0, progress_interval: 1.0}}
  body:     {backend: sim, options: {height: 1.65, chair_distance: 4.5, walk_distance: 3.0}}
