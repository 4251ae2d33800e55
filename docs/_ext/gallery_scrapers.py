"""An image scraper for sphinx-gallery: the GIF files that an example writes.

sphinx-gallery runs each example in its own folder. After each code block this scraper moves
every new ``*.gif`` there into the gallery's image folder, so the animation that the example
made at build time is what the page shows, and the source tree stays clean.
"""

from pathlib import Path
from shutil import move

from sphinx_gallery.scrapers import figure_rst


def gif_scraper(block, block_vars, gallery_conf):
    """Move the GIFs written by a code block next to the example's images; their reST."""
    written = sorted(Path(block_vars["src_file"]).parent.glob("*.gif"))
    images = []
    for gif in written:
        image = Path(block_vars["image_path_iterator"].next()).with_suffix(".gif")
        move(gif, image)
        images.append(str(image))
    return figure_rst(images, gallery_conf["src_dir"])
