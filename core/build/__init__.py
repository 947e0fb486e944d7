"""The build, between the search structures and retrieval: the one pipeline that turns a
library folder into everything retrieval searches and caches the result (pipeline), and
the content-keyed, atomic cache it is stored in (cache).
"""
