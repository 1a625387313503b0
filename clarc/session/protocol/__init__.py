"""CGA protocols: the items, options, scores and wording of a test.

A protocol file (``protocols/<id>.yaml``) holds one test -- the Barthel index,
a cognitive screening, the Timed Get Up & Go -- in every language it declares.
:func:`load_protocol` reads and checks it (safe YAML, errors at
``file:line:col``); :meth:`Protocol.for_session` picks a language and fills
the wording for one patient, giving the :class:`Instance` a session runs.
Every item of an instance is a list of numbered options with scores, so an
answer "two" (spoken, touched or typed) works the same way for every item.

The package, one module a concept:

* :mod:`~clarc.session.protocol.model`: the protocol and its instance for a session;
* :mod:`~clarc.session.protocol.reader`: reading and checking a protocol file;
* :mod:`~clarc.session.protocol.answers`: the options of open items.

Open items:
    An item may declare ``check:`` instead of ``options:``: an answer the robot
    can verify (``weekday``, ``date``, ``month``, ``year``, ``season``,
    ``city``). Its options are built for each session from the session's date
    and place; the right one scores 1, the others 0, in a fixed order
    (:mod:`~clarc.session.protocol.answers` says which).

Bands:
    ``bands`` interpret the total. In a questionnaire ``min`` and ``max`` are
    integers, both inclusive, and the bands cover 0..max total without gaps
    (0-20, 21-60, ...). In a timed protocol (the total is in seconds) a band
    holds ``min <= t < max`` (0-10, 10-20, ...); the last may leave ``max`` out.

Example:
    >>> from datetime import datetime
    >>> s = load_protocol("barthel").for_session("en", "Carlos", datetime(2025, 3, 14))
    >>> s.max_total, s.items[0].id, [o.score for o in s.items[0].options]
    (100, 'feeding', [0, 5, 10])
    >>> s.interpret(85), s.interpret(95)
    ('moderate dependency', 'slight dependency')
"""

from clarc.session.protocol.answers import ANSWER_LISTS, CHECKS
from clarc.session.protocol.model import (Band, BandSpec, Instance, Item, ItemSpec, Option, OptionSpec,
                                          Protocol, ProtocolError, Text, UnknownProtocolError)
from clarc.session.protocol.reader import (KINDS, PHRASE_USES, PHRASES, PROTOCOLS_DIR, list_protocols,
                                           load_protocol)

__all__ = ["ANSWER_LISTS", "Band", "BandSpec", "CHECKS", "Instance", "Item", "ItemSpec", "KINDS",
           "Option", "OptionSpec", "PHRASES", "PHRASE_USES", "PROTOCOLS_DIR", "Protocol",
           "ProtocolError", "Text", "UnknownProtocolError", "list_protocols", "load_protocol"]
