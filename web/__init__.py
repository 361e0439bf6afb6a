"""socialdm's static web pages: the participant chat (``participant/``) and the admin dashboard (``admin/``)."""
