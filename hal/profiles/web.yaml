# A person takes the test on the web tablet: the robot's voice on this
# machine's speakers (espeak-ng when it is installed, else silent), the
# tablet a browser at clarc serve's /tablet/ROBOT (paired with the code the
# console shows). Nobody is scripted: the recogniser has no microphone and
# hears silence, so every answer is a press on the tablet. The rest is sim's:
# the synthetic camera shows a person in front of the robot, the body tracker
# a seated one.
profile: web
description: a person answers on the web tablet; espeak-ng voice when available; the rest simulated
roles:
  tts:      {backend: espeak, options: {}, fallback: silent}
  asr:      {backend: deaf}              # no microphone: silence at every timeout
  camera:   {backend: synthetic, options: {noise: 0, width: 320, height: 240}}  # drawn frames; a still scene is drawn once
  recorder: {backend: opencv}
  vision:   {backend: haar}
  panel:    {backend: sim, options: {latency: 0.05}}
  tablet:   {backend: web}               # clarc.web.tablet's page; hal.webtablet
  base:     {backend: sim, options: {max_speed: 0.4, max_turn_rate: 1.0, progress_interval: 1.0}}
  body:     {backend: sim, options: {height: 1.65, chair_distance: 4.5, walk_distance: 3.0}}
