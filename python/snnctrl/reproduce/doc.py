"""The report as a list of blocks, rendered to Markdown (figures as files) and to one
self-contained HTML page (the same figures embedded as base64 PNGs)."""

import base64
import html
import pathlib
import re


class Doc:
    """Report blocks rendered to Markdown and to self-contained HTML.

    Parameters
    ----------
    out_dir : pathlib.Path
        Folder the Markdown's figure links are relative to.
    """

    def __init__(self, out_dir):
        self.out = pathlib.Path(out_dir)
        self.blocks = []

    def h(self, level, text):
        """Add a heading of level 1 to 4.

        Parameters
        ----------
        level : int
        text : str
        """
        self.blocks.append(("h", level, text))

    def p(self, text):
        """Add a paragraph (``**bold**``, backticks and links allowed).

        Parameters
        ----------
        text : str
        """
        self.blocks.append(("p", text))

    def ul(self, items):
        """Add a bullet list (nothing when empty).

        Parameters
        ----------
        items : list of str
        """
        if items:
            self.blocks.append(("ul", list(items)))

    def table(self, header, rows):
        """Add a table.

        Parameters
        ----------
        header : list of str
        rows : list of list
        """
        self.blocks.append(("table", [str(h) for h in header], [[str(c) for c in r] for r in rows]))

    def img(self, path, caption):
        """Add a figure.

        Parameters
        ----------
        path : pathlib.Path
        caption : str
        """
        self.blocks.append(("img", pathlib.Path(path), caption))

    # ---------------------------------------------------------------- render
    def markdown(self):
        """Render as Markdown (figures as relative links)."""
        out = []
        for b in self.blocks:
            kind = b[0]
            if kind == "h":
                out.append("#" * b[1] + " " + b[2])
            elif kind == "p":
                out.append(b[1])
            elif kind == "ul":
                out.append("\n".join(f"* {i}" for i in b[1]))
            elif kind == "table":
                esc = [[c.replace("|", "\\|") for c in row] for row in [b[1]] + b[2]]
                lines = ["| " + " | ".join(esc[0]) + " |", "|" + "---|" * len(esc[0])]
                lines += ["| " + " | ".join(r) + " |" for r in esc[1:]]
                out.append("\n".join(lines))
            elif kind == "img":
                rel = b[1].relative_to(self.out).as_posix()
                out.append(f"![{b[2]}]({rel})\n\n*{b[2]}*")
        return "\n\n".join(out) + "\n"

    @staticmethod
    def _inline(text):
        t = html.escape(text)
        t = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", t)
        t = re.sub(r"`(.+?)`", r"<code>\1</code>", t)
        t = re.sub(r"\[([^\]]+)\]\(([^)]+)\)", r'<a href="\2">\1</a>', t)
        return t

    def html(self, title):
        """Render as one self-contained HTML page (figures embedded as base64 PNG).

        Parameters
        ----------
        title : str
        """
        parts = [
            "<!DOCTYPE html><html><head><meta charset='utf-8'>",
            f"<title>{html.escape(title)}</title><style>",
            "body{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em;line-height:1.4}"
            "table{border-collapse:collapse;margin:.6em 0;font-size:13px}"
            "td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}"
            "td:first-child,th:first-child{text-align:left}th{background:#eee}"
            "img{max-width:100%;border:1px solid #ddd}figure{margin:1em 0}"
            "figcaption{font-style:italic;font-size:13px}pre{background:#f6f6f6;padding:.6em;overflow:auto}",
            "</style></head><body>",
        ]
        for b in self.blocks:
            kind = b[0]
            if kind == "h":
                parts.append(f"<h{b[1]}>{self._inline(b[2])}</h{b[1]}>")
            elif kind == "p":
                parts.append(f"<p>{self._inline(b[1])}</p>")
            elif kind == "ul":
                parts.append("<ul>" + "".join(f"<li>{self._inline(i)}</li>" for i in b[1]) + "</ul>")
            elif kind == "table":
                head = "".join(f"<th>{self._inline(c)}</th>" for c in b[1])
                body = "".join("<tr>" + "".join(f"<td>{self._inline(c)}</td>" for c in r) + "</tr>" for r in b[2])
                parts.append(f"<table><tr>{head}</tr>{body}</table>")
            elif kind == "img":
                data = base64.b64encode(b[1].read_bytes()).decode() if b[1].exists() else ""
                parts.append(f"<figure><img alt='{html.escape(b[2])}' src='data:image/png;base64,{data}'>"
                             f"<figcaption>{self._inline(b[2])}</figcaption></figure>")
        parts.append("</body></html>")
        return "\n".join(parts)
