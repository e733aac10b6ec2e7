"""Sub-commands of ``cogmap``; see :mod:`kbs.cli`. Each module: ``register(subparsers)``."""


def add_db_argument(parser) -> None:
    """``--db URL``: the knowledge base every command that reads or writes one takes."""
    parser.add_argument("--db", metavar="URL", default=None,
                        help="knowledge base: SQLAlchemy URL or SQLite file "
                             "(default $COGMAP_DB or ./knowledge.db)")
