"""MkDocs hook: the docstrings' Sphinx roles (:func:`name`, :class:`~pkg.Name`, ...) shown as code in the API
reference.  mkdocstrings renders ``:func:`x``` as the text ``:func:`` before ``<code>x</code>``; this drops the
role and a leading ``~`` (Sphinx's "last component only" mark), keeping the full dotted name.
"""
from __future__ import annotations

import re

ROLE = re.compile(r":(?:py:)?(?:func|class|mod|meth|attr|data|exc|obj|const):<code>~?")


def on_page_content(html, page, config, files):
    """Called by mkdocs with each page's HTML; returns it with the roles removed."""
    return ROLE.sub("<code>", html)
