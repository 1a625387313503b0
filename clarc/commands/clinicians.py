"""The clinicians who may log in to the console (clarc serve).

  clarc clinicians add C01 --name "Dr. Vega"          asks for the password twice
  clarc clinicians add C01 --name "Dr. Vega" --password-file pw.txt
  clarc clinicians list
  clarc clinicians disable C01                        can no longer log in; records stay

Passwords are stored as scrypt hashes in the CGAmed store (--db PATH,
default clarc.db); a password file's first line is the password.
"""

from __future__ import annotations

import argparse
import getpass
import sys
from pathlib import Path

from clarc.errors import UsageError
from clarc.session import accounts
from clarc.session.store import Store


def add_arguments(p: argparse.ArgumentParser) -> None:
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--db", default="clarc.db", metavar="PATH", help="the CGAmed store (default clarc.db)")
    sub = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    add = sub.add_parser("add", parents=[common], help="give a clinician an account")
    add.add_argument("id", metavar="ID")
    add.add_argument("--name", required=True, metavar="NAME")
    add.add_argument("--password-file", metavar="F", help="read the password from F's first line "
                     "(default: ask for it)")
    sub.add_parser("list", parents=[common], help="the clinicians, with their accounts")
    dis = sub.add_parser("disable", parents=[common], help="a clinician can no longer log in")
    dis.add_argument("id", metavar="ID")


def run(args: argparse.Namespace) -> int:
    if args.action != "add" and not Path(args.db).is_file():
        raise UsageError(f"no CGAmed store at {args.db}: give its file with --db PATH")
    with Store(args.db) as store:
        if args.action == "add":
            accounts.add_clinician(store, args.id, args.name, _password(args.password_file))
            accounts.audit(store, None, "account added", f"clinician {args.id} (clarc clinicians add)")
            print(f"clinician {args.id} ({args.name}) can log in to the console")
        elif args.action == "disable":
            accounts.disable(store, args.id)
            accounts.audit(store, None, "account disabled", f"clinician {args.id} (clarc clinicians disable)")
            print(f"clinician {args.id} can no longer log in")
        else:
            rows = accounts.clinicians(store)
            if not rows:
                print("no clinicians")
            for r in rows:
                state = "disabled" if r["disabled"] else ("account" if r["account"] else "no account")
                print(f"{r['id']:<12} {state:<10} {r['name'] or ''}")
    return 0


def _password(path: str | None) -> str:
    if path is not None:
        try:
            text = Path(path).read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as e:
            raise UsageError(f"--password-file {path}: cannot read it ({e})") from None
        lines = text.splitlines()
        if not lines or not lines[0]:
            raise UsageError(f"--password-file {path}: its first line is empty")
        return lines[0]
    if not sys.stdin.isatty():
        raise UsageError("no terminal to ask for the password on: give --password-file F")
    first = getpass.getpass("password: ")
    if getpass.getpass("again: ") != first:
        raise UsageError("the two passwords differ")
    return first
