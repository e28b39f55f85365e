"""Mount design: the problem as plain data (``problem``; from a ``kind: optimize`` spec:
``spec``, checked: ``checks``), the NLP (``nlp``, ``terms``) built from its blocks
(``collocation``, ``hill``, ``monodromy_block``, ``averaged``) and constraint families
(``constraints``, with ``aggregate``, ``modal``, ``windows``, ``symbolic``), Ipopt
(``ipopt``), the first round and the outer loop (``search``, ``rounds``, ``starts`` on an
executor), the pipeline (``optimizer``), the verification independent of the NLP
(``stability_test``, ``verify``, ``verdict``, ``messages``), the result
(``result``, ``verification``), the re-linearised optimum (``relinearise``) and Ctrl-C
handling (``interrupt``). docs/optimisation.md maps each equation to its class."""
