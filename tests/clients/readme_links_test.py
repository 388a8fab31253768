"""Every relative link of README.md and docs/*.md points at a file that exists, and an anchor at a heading;
the README stays a page a newcomer reads (at most 200 lines).

usage: readme_links_test.py SOURCE_DIR

Links inside fenced code are not links. Anchors are compared with GitHub's heading slugs (lower
case, punctuation dropped, spaces as hyphens).
"""

import glob
import os
import re
import sys
import unittest

SOURCE = os.path.abspath(sys.argv[1])
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def without_code(text):
    return re.sub(r"```.*?```", "", text, flags=re.S)


def slug(heading):
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def headings(path):
    with open(path, encoding="utf-8") as f:
        return {slug(h) for h in re.findall(r"^#+\s+(.*)$", without_code(f.read()), re.M)}


class ReadmeLinksTest(unittest.TestCase):
    def test_every_relative_link_resolves(self):
        pages = [os.path.join(SOURCE, "README.md")] + sorted(glob.glob(os.path.join(SOURCE, "docs", "*.md")))
        broken = []
        for page in pages:
            with open(page, encoding="utf-8") as f:
                text = without_code(f.read())
            for target in LINK.findall(text):
                if re.match(r"[a-z]+:", target):
                    continue  # http:, https:, mailto: — not this repository's
                path, _, anchor = target.partition("#")
                where = os.path.normpath(os.path.join(os.path.dirname(page), path)) if path else page
                if not os.path.exists(where):
                    broken.append(f"{os.path.relpath(page, SOURCE)}: {target} (no such file)")
                elif anchor and anchor not in headings(where):
                    broken.append(f"{os.path.relpath(page, SOURCE)}: {target} (no such heading)")
        self.assertEqual(broken, [])

    def test_the_readme_is_a_newcomers_page(self):
        # At most 200 lines: what Trompe is, the two commands, examples, the API, the limits and links.
        # Figures belong in docs/ with the command that made them.
        with open(os.path.join(SOURCE, "README.md"), encoding="utf-8") as f:
            lines = f.read().splitlines()
        self.assertLessEqual(len(lines), 200, "README.md grew past 200 lines: move the detail to docs/")


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
