"""Mount design: the NLP (``nlp``), its symbolic building blocks (``symbolic``: the
monodromy and collocation in CasADi, eigenvalue callbacks), Ipopt (``optimizer``), the
verification independent of the NLP (``verify``) and Ctrl-C handling (``interrupt``)."""
