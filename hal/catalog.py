"""Every backend the HAL offers, in one place: role -> name -> module:Class.

Nothing here is imported until a profile chooses it (see :mod:`hal.base`).
"""

from hal.base import register

register("tts", "espeak", "hal.tts.espeak:EspeakTTS")  # pyttsx3 on espeak-ng
register("tts", "silent", "hal.tts.silent:SilentTTS")  # duration estimated from the text
register("asr", "pocketsphinx", "hal.asr.sphinx:PocketSphinxASR")  # grammar-constrained, offline
register("asr", "vosk", "hal.asr.vosk_asr:VoskASR")  # needs a model directory
register("asr", "scripted", "hal.asr.scripted:ScriptedASR")  # a scenario's answers
register("asr", "spoken", "hal.asr.spoken:SpokenPatientASR")  # scripted, said by espeak-ng, heard
register("asr", "deaf", "hal.asr.deaf:DeafASR")  # no microphone: silence at every timeout
register("camera", "opencv", "hal.camera:OpenCVCamera")  # a device index or a video file
register("camera", "synthetic", "hal.camera:SyntheticCamera")  # drawn frames, no camera
register("recorder", "opencv", "hal.recorder:VideoRecorder")  # VideoWriter with overlays
register("vision", "haar", "hal.vision:HaarDetector")  # OpenCV's Haar cascades
register("panel", "sim", "hal.touch:SimPanel")  # the robot's chest touchscreen
register("tablet", "sim", "hal.touch:SimTablet")  # the big-button answer tablet
register("tablet", "web", "hal.webtablet:WebTablet")  # the tablet as a web page (clarc serve's /tablet/ROBOT)
register("base", "sim", "hal.drive:SimBase")  # CogniDrive's mobile base
register("body", "sim", "hal.body:SimBodyTracker")  # Kinect-like joints for Get Up & Go
