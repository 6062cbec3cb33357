# placeholder during bring-up
