"""MBMAP's desktop application (PySide6 + pyqtgraph).

The app holds no physics: it edits immutable robot and trajectory descriptions, asks the engine
(and the projects layer) to evaluate, save and load them, and shows the results. Entry point:
`app.main.run_gui`.
"""
