# The simulated patient of sim, but the robot hears them for real: each scripted
# answer is said by espeak-ng in the patient's own voice (a female variant, not
# the robot's), mixed with white noise at 20 dB SNR, and recognised by
# pocketsphinx with the question's grammar, as a microphone's audio would be.
# English only (pocketsphinx's bundled model); needs espeak-ng and pocketsphinx.
profile: hearing
description: simulated patient said by espeak-ng, with noise, heard by pocketsphinx
roles:
  tts:      {backend: espeak, options: {}, fallback: silent}
  asr:      {backend: spoken, options: {snr_db: 20}}   # noise: white|pink, seed, voice: f3
  camera:   {backend: synthetic, options: {noise: 0, width: 320, height: 240}}  # drawn frames; a still scene is drawn once
  recorder: {backend: opencv}
  vision:   {backend: haar}
  panel:    {backend: sim, options: {latency: 0.05}}
  tablet:   {backend: sim, options: {latency: 0.12}}
  base:     {backend: sim, options: {max_speed: 0.4, max_turn_rate: 1.0, progress_interval: 1.0}}
  body:     {backend: sim, options: {height: 1.65, chair_distance: 4.5, walk_distance: 3.0}}
