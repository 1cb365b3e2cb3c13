"""The design report and the validation page.

The document model, its sections, its HTML and Markdown renderers. May
import: everything below it (the ground floor, the physics topics, ``gates``,
``spec``, ``plots``); never ``cli``.
"""
