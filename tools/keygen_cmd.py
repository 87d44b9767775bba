"""``aar keygen FILE``: write a new MAVLink 2 signing key file.

The file holds one random passphrase (256 bits from the operating system's CSPRNG), created
with mode 0600; it is never overwritten. The signing secret is SHA-256 of the passphrase,
as MAVProxy's ``signing setup PASSPHRASE`` and QGroundControl derive it, so the same
passphrase configures a ground station (``link.signing``). Use the file with
``--signing-key FILE`` on ``aar fcs``, ``aar sil`` and ``aar monitor``, or the setting
``mavlink.signing_key``.
"""

from __future__ import annotations

import argparse

HELP = "write a new MAVLink 2 signing key file (mode 0600)"


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE", help="key file to create (must not exist)")
    p.add_argument(
        "--show",
        action="store_true",
        help="also print the passphrase (for MAVProxy: signing setup PASSPHRASE)",
    )


def run(args: argparse.Namespace) -> int:
    from link.params import ParamError
    from link.signing import write_key_file

    try:
        phrase = write_key_file(args.file)
    except FileExistsError:
        raise ParamError("FILE", f"{args.file} exists (not overwritten)") from None
    except OSError as exc:
        raise ParamError("FILE", f"cannot write {args.file}: {exc.strerror or exc}") from None
    print(f"aar keygen: wrote {args.file} (mode 0600)")
    if args.show:
        print(phrase)
    return 0
