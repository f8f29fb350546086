"""The interactive mode (Kunze et al. 2012, section V-B, the paper's iPad interface) as a web application.

`python -m executive serve` (executive/commands/serve.py) starts `app.create_app`: a Starlette application
served by uvicorn with the page (static/), a JSON API and server-sent events of the running mission.
    app.py         the routes, the API's errors, the server's state
    world.py       the scenario resolved against its knowledge, in the server's knowledge thread
    locations.py   terms -> concepts, and the list of possible locations (the trees' own ranking)
    appearance.py  images of an object's appearance: camera crops from earlier missions, rendered models
    render_model.py  the class model's picture, rendered by Drake's VTK in a child process
    floor_plan.py  a floor of the map as SVG
    missions.py    one mission at a time in a child process (others queued); its events fanned out to the browsers
    serving.py     uvicorn's server, stopping the running mission at SIGINT or SIGTERM itself
Nothing here is imported by knowledge/ or trees/.
"""
