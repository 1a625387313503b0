"""Audio helpers the recognisers share: reading WAVs, resampling, speech energy, the microphone."""

from __future__ import annotations

import wave
from math import gcd
from pathlib import Path
from typing import Any

import numpy as np

from hal.base import DeviceError

__all__ = ["open_microphone", "read_wav", "resample", "speech_seconds"]


def read_wav(path: str | Path, rate: int = 16000) -> np.ndarray:
    """A WAV file's samples as mono int16 at ``rate`` Hz.

    Raises:
        DeviceError: missing, unreadable or not 16-bit PCM.
    """
    try:
        with wave.open(str(path), "rb") as w:
            width, channels, src = w.getsampwidth(), w.getnchannels(), w.getframerate()
            data = w.readframes(w.getnframes())
    except (OSError, EOFError, wave.Error) as e:
        raise DeviceError(f"cannot read WAV {path}: {e}") from e
    if width != 2:
        raise DeviceError(f"{path}: {8 * width}-bit audio; the recognizers read 16-bit PCM")
    samples = np.frombuffer(data, dtype="<i2").astype(np.float64)
    if channels > 1:
        samples = samples.reshape(-1, channels).mean(axis=1)
    samples = resample(samples, src, rate)
    return np.clip(np.round(samples), -32768, 32767).astype(np.int16)


def resample(samples: np.ndarray, src: int, dst: int) -> np.ndarray:
    """Change the sampling rate: polyphase filtering (scipy), else linear interpolation."""
    if src == dst or len(samples) == 0:
        return samples
    try:  # scipy is optional (not a dependency): imported where it is used, if it is there
        from scipy.signal import resample_poly
    except ImportError:
        n = int(round(len(samples) * dst / src))
        return np.interp(np.arange(n) * (src / dst), np.arange(len(samples)), samples)
    g = gcd(src, dst)
    return resample_poly(samples, dst // g, src // g)


def speech_seconds(samples: np.ndarray, rate: int = 16000, threshold_db: float = -40.0,
                   frame: float = 0.03) -> float:
    """Seconds of frames louder than ``threshold_db`` dBFS (RMS): 0 means silence."""
    n = max(1, int(rate * frame))
    count = len(samples) // n
    if count == 0:
        return 0.0
    frames = samples[: count * n].astype(np.float64).reshape(count, n) / 32768.0
    rms = np.sqrt(np.mean(frames ** 2, axis=1))
    loud = rms > 10 ** (threshold_db / 20)
    return float(np.count_nonzero(loud)) * n / rate


def open_microphone(rate: int, blocksize: int) -> Any:
    """A sounddevice input stream (16-bit mono), or DeviceError saying why not."""
    try:  # optional, and only a real microphone needs it: imported when one is opened
        import sounddevice as sd
    except (ImportError, OSError) as e:  # OSError: the PortAudio library is missing
        raise DeviceError(f"no microphone: {e} (pip install sounddevice; "
                          f"apt install libportaudio2)") from e
    try:
        sd.check_input_settings(samplerate=rate, channels=1, dtype="int16")
        return sd.RawInputStream(samplerate=rate, blocksize=blocksize, channels=1,
                                 dtype="int16")
    except Exception as e:  # PortAudioError, ValueError: no input device
        raise DeviceError(f"no microphone: no audio input device ({e})") from e
