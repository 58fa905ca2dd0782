"""People on the site, for ``tvo crowd``: a social force pedestrian model (:mod:`.walkers`), the
robot driving among them with Nav2-like collision zones (:mod:`.trip`), and the experiment that
pairs trips with and without the closures (:mod:`.experiment`)."""
