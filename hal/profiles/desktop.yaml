# A desktop or laptop standing in for the robot: its webcam, microphone and
# speakers; the robot's touchscreens, base and body tracker stay simulated.
profile: desktop
description: webcam, offline speech recognition and espeak-ng voice; the rest simulated
roles:
  tts:      {backend: espeak, options: {}, fallback: silent}
  asr:      {backend: pocketsphinx}      # grammar-constrained, its wheel ships an en-US model
  camera:   {backend: opencv, options: {source: 0}, fallback: {backend: synthetic, options: {}}}  # device 0
  recorder: {backend: opencv}
  vision:   {backend: haar}
  panel:    {backend: sim}
  tablet:   {backend: sim}
  base:     {backend: sim}
  body:     {backend: sim}
