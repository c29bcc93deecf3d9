"""Benchmark recordings fetched from their original repositories (docs/real_data.md section 3).

The workbench does not ship third-party data.  :func:`skab` fetches one file of
the Skoltech Anomaly Benchmark (SKAB; Katser & Kozitsin 2020, GPL-3.0) with
`pooch <https://www.fatiando.org/pooch/>`_ from the benchmark's GitHub
repository at a pinned commit, checks it against the SHA-256 of
:data:`SKAB_SHA256` and returns its path in the local cache.  The cache folder is
``$TRANSCEND_LAB_DATA`` when set, else pooch's per-user cache
(``pooch.os_cache('transcend_lab')``); it has the layout of the repository
(``data/valve1/0.csv``), so a folder that already holds the files (a copy of
the benchmark) works as a pre-filled cache and nothing is downloaded.

Examples
--------
>>> sorted(SKAB_SHA256)[:2]
['data/anomaly-free/anomaly-free.csv', 'data/other/1.csv']
>>> skab_path("valve1/0")
'data/valve1/0.csv'
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["skab", "skab_path", "skab_names", "cache_dir", "cached", "missing_for_notebook",
           "SKAB_COMMIT",
           "SKAB_URL", "SKAB_SHA256"]

#: The pinned commit of github.com/waico/SKAB.
SKAB_COMMIT: str = "b2c0d46c2971dcbfe71e26087b6d231998bb91c2"
#: Raw-file URL prefix at that commit.
SKAB_URL: str = f"https://raw.githubusercontent.com/waico/SKAB/{SKAB_COMMIT}/"
#: SHA-256 of every CSV of the benchmark at that commit (path relative to the repository).
SKAB_SHA256: dict[str, str] = {
    "data/anomaly-free/anomaly-free.csv":
        "7641a8742957100ef424dd97adfb3eeab27d4d180645fe2b3c49b7f7146ae9a6",
    "data/other/1.csv": "3beaf861bdfe9b4f4eff8e7567c1dd3f506fbd0ce667fc9399d04bd2dc70623d",
    "data/other/10.csv": "72683644f6f17689f619076a66a9ec02cbc0502bd669924c4c33951d1bdad9b0",
    "data/other/11.csv": "98a2fff3b6516205ae2e12f2dd30d7f08465fe4321a1bd5cf823396985ecb37b",
    "data/other/12.csv": "b0882efbcf2669223ae78bee61c9f10074a9b2375f0e86b8957ae5ce4aad1e72",
    "data/other/13.csv": "b3f1da02064d11234836a9fa1a2536bb0d3b6c6998ab60b0b71869b98e94d860",
    "data/other/14.csv": "c7f361e55397cc9efd4a76b6876111eda79b650d10aeb007342ca5972152eaef",
    "data/other/2.csv": "951c326bf36366fa7615b8f28d22f80b3878036069a690f42b3e223737a6a8d1",
    "data/other/3.csv": "f3c19a89f74f62a475c246b9263f161f7a734dd88304de803939cebaa55c7ebd",
    "data/other/4.csv": "56ca23f4eb61d1347d079eb9a35c60a59b8b64e160c00dd0c2ec69e0df0b2a4b",
    "data/other/5.csv": "7347b326df3a92c0810c69add0e5621939af7a1c1cb4755081d088e72d36920f",
    "data/other/6.csv": "eb8f05622a62c855040ea358b87be35fb1a4a3720ba0610569bab384db4b6e04",
    "data/other/7.csv": "1bee14f49bfc817ba2c335fb427baa71153d8f8ab52e72652f15f74e4b77daec",
    "data/other/8.csv": "12c138ed99c198e0a7ece886fe01bfd16bbdde206fad6c5d74322b6b9d6488d0",
    "data/other/9.csv": "11c4514b0bc706acff637fea6707ad9258ac878fe9dff3d0b11d2b618d94d8ea",
    "data/valve1/0.csv": "16af3f71313a23dd33d9b7b8065d836d05c3f9257588881cc7fbe07c076d9dc8",
    "data/valve1/1.csv": "fe4493bf805baef4e6dfb864094275d8cc2ea80a16b3735e2752b18b6aefd812",
    "data/valve1/10.csv": "ee16be8e4b870c779491e3d1dc9e0ecbfaf29eb013e032abff7a33f2cbbfe2ad",
    "data/valve1/11.csv": "89660fae4ed5c918db014409bbbc29f498fd99c7e956fab2620d18dea700a973",
    "data/valve1/12.csv": "90adfa9bc86d4556e6a4ce734436fd5685af79c189cd9828f8df75a7f468ce07",
    "data/valve1/13.csv": "d6cb6a97437215d3066a87e1fcc5fa4e68017629c043c5315920e3cf1060841c",
    "data/valve1/14.csv": "5f0bb9bc33c5e6c259263e32e25915c4d24c82b0a94554d48808626da05c1d71",
    "data/valve1/15.csv": "75cc86ab25d7091eee024739fa06d048753480d5d7d1507077231cab4f1b7a7e",
    "data/valve1/2.csv": "90492413469261886c8896c327241448df5da73fd7739cabfec8dd82de3c0ce4",
    "data/valve1/3.csv": "cb6afea108eddfd8447307e405f86bbb764b8d8e9130d7849a46e1303e19b8b2",
    "data/valve1/4.csv": "983aed9dc09991a57911091373c580e1b86d06aa983cd51678f108fd8d709654",
    "data/valve1/5.csv": "78974991ec87b7f9b9b6b2944f4b525468a9beb36c59b06cd7650d9a15eca14a",
    "data/valve1/6.csv": "97469c0e0c9c0e0ee5d30794f1f36c6785df5816a112a8b16c59637e8c894685",
    "data/valve1/7.csv": "ca2c9c6d6fa302c642acec6fbedac495bd12fececeee0a755d45a54e340e0f30",
    "data/valve1/8.csv": "0c4afb92248b5b35b4c9d734a91ed8318346901f04579074903730569e60416c",
    "data/valve1/9.csv": "2aa1ae1b2ff505caecda24802b877dc686924bbbeeb7e7db4faa261efb5ed5bd",
    "data/valve2/0.csv": "a6670e7a68c7c6ba62c649bd9d350633e80db624578e9529f2b736ced5e32bde",
    "data/valve2/1.csv": "b35d27f664eb0851ab73e5eb06633404c7eeaf532edff7e40c68eb9379f2012b",
    "data/valve2/2.csv": "2c3005cf28b88db715b7f4694e826ff252cba4dbb1eba679b040961f80477e60",
    "data/valve2/3.csv": "86927555d5c523e587d41500bd5dee4e2468289ec1b988ac17755aeae697d7f8",
}


def skab_names() -> list[str]:
    """Every file of the benchmark as a short name (``'valve1/0'``), in a natural order.

    >>> skab_names()[:3], len(skab_names())
    (['anomaly-free/anomaly-free', 'other/1', 'other/2'], 35)
    """
    def key(p: str) -> tuple[str, int]:
        folder, stem = p[len("data/"):-len(".csv")].split("/")
        return folder, int(stem) if stem.isdigit() else -1
    return [p[len("data/"):-len(".csv")] for p in sorted(SKAB_SHA256, key=key)]


def skab_path(name: str) -> str:
    """The repository path of a SKAB file: ``'valve1/0'`` -> ``'data/valve1/0.csv'``.

    Accepts the short name, ``'valve1/0.csv'`` or the full path.

    Raises
    ------
    ValueError
        For a name that is not a file of the benchmark.
    """
    if not isinstance(name, str):
        raise TypeError(f"name: expected a string such as 'valve1/0', got {type(name).__name__}")
    p = name if name.startswith("data/") else f"data/{name}"
    p = p if p.endswith(".csv") else f"{p}.csv"
    if p not in SKAB_SHA256:
        raise ValueError(f"name: {name!r} is not a SKAB file; expected one of "
                         f"{', '.join(skab_names())}")
    return p


def cache_dir() -> Path:
    """``$TRANSCEND_LAB_DATA`` if set, else pooch's per-user cache for transcend_lab."""
    env = os.environ.get("TRANSCEND_LAB_DATA")
    if env:
        return Path(env).expanduser()
    import pooch

    return Path(pooch.os_cache("transcend_lab"))


def cached(name: str) -> Path | None:
    """The cached copy of a SKAB file if it is in :func:`cache_dir` (not checked), else None."""
    path = cache_dir() / skab_path(name)
    return path if path.is_file() else None


def missing_for_notebook(path: str | os.PathLike[str]) -> list[str]:
    """The SKAB files a notebook needs (its metadata ``transcend_lab.requires_skab``)
    that are not in :func:`cache_dir`; ``[]`` for a notebook on simulated data.

    Notebooks never download: the test suites skip such a notebook with a message.

    >>> import json, pathlib, tempfile
    >>> nb = pathlib.Path(tempfile.mkdtemp()) / 'simulated.ipynb'
    >>> _ = nb.write_text(json.dumps({'metadata': {}, 'cells': []}))
    >>> missing_for_notebook(nb)
    []
    """
    import json

    meta = json.loads(Path(path).read_text(encoding="utf-8")).get("metadata", {})
    needs = meta.get("transcend_lab", {}).get("requires_skab", [])
    return [n for n in needs if cached(n) is None]


def skab(name: str, *, download: bool = True) -> Path:
    """Fetch one SKAB file (``'valve1/0'``) and return its local path.

    The file comes from :data:`SKAB_URL` (the benchmark at :data:`SKAB_COMMIT`)
    through ``pooch.retrieve`` into :func:`cache_dir`, and its SHA-256 is checked
    against :data:`SKAB_SHA256` (also for a file already in the cache: pooch
    fetches it again if it does not match).

    Parameters
    ----------
    name : str
        ``'valve1/0'``, ``'anomaly-free/anomaly-free'``... (:func:`skab_names`).
    download : bool, default True
        False: never touch the network; raise FileNotFoundError when the file is
        not in the cache (tests and CI).

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        For an unknown name, or (from pooch) a file whose hash does not match.
    FileNotFoundError
        With ``download=False`` and the file not cached.
    """
    rel = skab_path(name)
    folder = cache_dir()
    target = folder / rel
    if not download:
        if not target.is_file():
            raise FileNotFoundError(f"{target}: SKAB file {name!r} not in the cache "
                                    f"{folder} (set TRANSCEND_LAB_DATA, or allow the download)")
        import pooch

        digest = pooch.file_hash(str(target))
        if digest != SKAB_SHA256[rel]:
            raise ValueError(f"{target}: SHA-256 {digest} does not match the benchmark's "
                             f"{SKAB_SHA256[rel]}")
        return target
    import pooch

    return Path(pooch.retrieve(SKAB_URL + rel, known_hash=f"sha256:{SKAB_SHA256[rel]}",
                               fname=Path(rel).name, path=folder / Path(rel).parent,
                               progressbar=False))
